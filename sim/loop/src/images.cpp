#include "images.hpp"

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "trail/common/files.hpp"
#include "trail/common/validation.hpp"

namespace trail::loop {
namespace fs = std::filesystem;
using common::InputError;

namespace {

unsigned Big16(const std::string& b, size_t at) {
  return (static_cast<unsigned char>(b[at]) << 8) | static_cast<unsigned char>(b[at + 1]);
}
unsigned long Big32(const std::string& b, size_t at) {
  return (static_cast<unsigned long>(Big16(b, at)) << 16) | Big16(b, at + 2);
}

// What the header says, for the two formats the bed's logs and the
// photograph sets use; "" when fine (or another format: OpenCV decides).
std::string HeaderProblem(const std::string& bytes) {
  long long width = -1, height = -1;
  if (bytes.rfind("\x89PNG\r\n\x1a\n", 0) == 0) {
    if (bytes.size() < 33) return "a truncated PNG (no header)";
    width = static_cast<long long>(Big32(bytes, 16));
    height = static_cast<long long>(Big32(bytes, 20));
    if (bytes.size() < 12 || bytes.find("IEND", bytes.size() >= 64 ? bytes.size() - 64 : 0) == std::string::npos)
      return "a truncated PNG (no IEND chunk at its end)";
  } else if (bytes.size() >= 3 && bytes.rfind("\xff\xd8\xff", 0) == 0) {
    // The frame header (SOF0-SOF15 but DHT, JPG and DAC) has the size.
    for (size_t i = 2; i + 9 < bytes.size();) {
      if (static_cast<unsigned char>(bytes[i]) != 0xFF) return "a JPEG whose markers are broken";
      const unsigned marker = static_cast<unsigned char>(bytes[i + 1]);
      if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {
        i += 2;
        continue;
      }
      const unsigned length = Big16(bytes, i + 2);
      if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
        height = Big16(bytes, i + 5);
        width = Big16(bytes, i + 7);
        break;
      }
      i += 2 + length;
    }
    // The end-of-image marker ends a whole file (trailing padding allowed).
    const size_t from = bytes.size() > 4096 ? bytes.size() - 4096 : 0;
    if (bytes.find("\xff\xd9", from) == std::string::npos) return "a truncated JPEG (no end-of-image marker)";
  }
  if (width == 0 || height == 0) return "an image of no pixels";
  if (width > 0 && height > 0 && static_cast<double>(width) * static_cast<double>(height) > static_cast<double>(kMaxImagePixels))
    return std::to_string(width) + " x " + std::to_string(height) + " pixels, more than the " +
           std::to_string(kMaxImagePixels) + " allowed";
  return "";
}

}  // namespace

cv::Mat ReadImageFile(const fs::path& path, int flags, const std::string& where) {
  const std::string at = (where.empty() ? "" : where + ": ") + path.string();
  if (fs::is_directory(path)) throw InputError(at + ": is a folder, not an image");
  if (!fs::is_regular_file(path)) throw InputError(at + ": image file not found");
  const std::string bytes = common::ReadFile(path);
  if (const std::string problem = HeaderProblem(bytes); !problem.empty()) throw InputError(at + ": " + problem);
  cv::Mat img;
  try {
    img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), flags);
  } catch (const cv::Exception& e) {
    throw InputError(at + ": cannot decode image (" + e.msg + ")");
  }
  if (img.empty()) throw InputError(at + ": cannot decode image (allowed: any format OpenCV reads, e.g. JPEG, PNG)");
  return img;
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path.string() + ": cannot write (" + e.msg + ")");
  }
  if (!ok) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace trail::loop
