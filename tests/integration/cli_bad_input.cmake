# Bad input at the command line: exit status 2, a message naming the file and
# the key, and nothing left in --out.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(expect_failure name expect_text)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "${name}: expected exit status 2 (bad input), got ${rc}\n${out}${err}")
  endif()
  string(FIND "${err}" "${expect_text}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${name}: stderr lacks '${expect_text}':\n${err}")
  endif()
  message(STATUS "${name}: exit ${rc}: ${err}")
endfunction()

file(WRITE "${WORK_DIR}/unknown.yaml" "world:\n  trail:\n    lenght_m: 50\n")
expect_failure(unknown_key "unknown key 'world.trail.lenght_m'"
               ${TRAILBED} run "${WORK_DIR}/unknown.yaml" --out "${WORK_DIR}/out_unknown")
file(WRITE "${WORK_DIR}/type.yaml" "camera:\n  width: [1, 2]\n")
expect_failure(wrong_type "camera.width" ${TRAILBED} run "${WORK_DIR}/type.yaml" --out "${WORK_DIR}/out_type")
file(WRITE "${WORK_DIR}/negative.yaml" "world:\n  trail:\n    width_min_m: -0.5\n")
expect_failure(negative_width "world.trail.width_min_m" ${TRAILBED} run "${WORK_DIR}/negative.yaml" --out "${WORK_DIR}/out_negative")
file(WRITE "${WORK_DIR}/broken.yaml" "world: {trail: [\n")
expect_failure(broken_yaml "YAML syntax error" ${TRAILBED} run "${WORK_DIR}/broken.yaml" --out "${WORK_DIR}/out_broken")
expect_failure(missing_file "scenario file not found" ${TRAILBED} run "${WORK_DIR}/nope.yaml" --out "${WORK_DIR}/out_missing")
file(WRITE "${WORK_DIR}/not_an_image.jpg" "this is text")
expect_failure(bad_image "cannot decode image" ${TRAILBED} find-trail "${WORK_DIR}/not_an_image.jpg" --json "${WORK_DIR}/out.json")
expect_failure(bad_option "" ${TRAILBED} run --no-such-option)
expect_failure(eval_bad_step "trailbed eval: --step = 0" ${TRAILBED} eval --step 0 --out "${WORK_DIR}/out_eval")
expect_failure(eval_bad_tracker "--tracker: foo not in {arc,kinect}" ${TRAILBED} eval --tracker foo --out "${WORK_DIR}/out_eval")
file(WRITE "${WORK_DIR}/one_kinect.yaml" "kinects:\n  - {side: left}\n")
expect_failure(eval_one_kinect "one_kinect.yaml: eval --tracker kinect: the scenario's kinects list has 1 entries"
               ${TRAILBED} eval "${WORK_DIR}/one_kinect.yaml" --tracker kinect --out "${WORK_DIR}/out_eval_kinect")
expect_failure(eval_worlds_of_default "--worlds 3: give a scenario file" ${TRAILBED} eval --worlds 3 --out "${WORK_DIR}/out_eval")
expect_failure(eval_bad_worlds "--worlds = -2 is invalid: must be in [0, 1000]"
               ${TRAILBED} eval "${WORK_DIR}/one_kinect.yaml" --worlds -2 --out "${WORK_DIR}/out_eval")
file(WRITE "${WORK_DIR}/arc_no_lens.yaml" "tracker:\n  kind: arc\n")
expect_failure(arc_without_fisheye "fisheye.enabled" ${TRAILBED} run "${WORK_DIR}/arc_no_lens.yaml" --out "${WORK_DIR}/out_arc")

# A log with a broken odometry file: named with its line.
file(MAKE_DIRECTORY "${WORK_DIR}/bad_log/images")
file(WRITE "${WORK_DIR}/bad_log/log.yaml" "format: trailbed-log 1\ntracker: triangle\n")
file(WRITE "${WORK_DIR}/bad_log/frames.csv" "t_s,image\n0,images/000000.png\n")
file(WRITE "${WORK_DIR}/bad_log/odometry.csv" "t_s,x_m,y_m,yaw_rad\n0,zero,0,0\n")
file(WRITE "${WORK_DIR}/bad_log/camera.yaml" "%YAML:1.0\n")
expect_failure(bad_log "odometry.csv:2: column 'x_m': 'zero' is not a number" ${TRAILBED} replay "${WORK_DIR}/bad_log" --out "${WORK_DIR}/out_replay")
expect_failure(no_log "no such log folder" ${TRAILBED} replay "${WORK_DIR}/no_log" --out "${WORK_DIR}/out_replay")

# realism: a folder that is not a labelled set, both sides given, a bad width.
file(MAKE_DIRECTORY "${WORK_DIR}/not_labelled")
expect_failure(realism_not_labelled "not_labelled: not a labelled image folder (it needs rgb/ and masks/"
               ${TRAILBED} realism --real "${WORK_DIR}/not_labelled" --frames "${WORK_DIR}/not_labelled"
               --out "${WORK_DIR}/out_realism")
expect_failure(realism_both_sides "give either scenario files or --frames DIR"
               ${TRAILBED} realism "${WORK_DIR}/unknown.yaml" --real "${WORK_DIR}/not_labelled"
               --frames "${WORK_DIR}/not_labelled" --out "${WORK_DIR}/out_realism")
expect_failure(realism_width "--width = 10" ${TRAILBED} realism --real "${WORK_DIR}/not_labelled"
               --frames "${WORK_DIR}/not_labelled" --width 10 --out "${WORK_DIR}/out_realism")

# dataset: a bad size, format, shard or vary key, a scenario that is not there.
expect_failure(dataset_size "--size '640by480' must be WxH" ${TRAILBED} dataset "${WORK_DIR}/one_kinect.yaml"
               --frames 4 --size 640by480 --out "${WORK_DIR}/out_dataset")
expect_failure(dataset_format "--format = 'tiff' is invalid: must be one of: jpg, png" ${TRAILBED} dataset
               "${WORK_DIR}/one_kinect.yaml" --frames 4 --format tiff --out "${WORK_DIR}/out_dataset")
expect_failure(dataset_shard "--shard" ${TRAILBED} dataset "${WORK_DIR}/one_kinect.yaml" --frames 4 --shard 3/2
               --out "${WORK_DIR}/out_dataset")
expect_failure(dataset_missing "nope.yaml: scenario file not found" ${TRAILBED} dataset "${WORK_DIR}/nope.yaml"
               --frames 4 --out "${WORK_DIR}/out_dataset")
file(WRITE "${WORK_DIR}/vary_range.yaml" "vary:\n  - {key: light.sun_elevation_deg, range: [10, 120]}\n")
expect_failure(check_vary_range "light.sun_elevation_deg = 120 is invalid: must be in [-90, 90]" ${TRAILBED} check
               "${WORK_DIR}/vary_range.yaml")
file(WRITE "${WORK_DIR}/vary_typo.yaml" "vary:\n  - {key: light.sun_elevation, range: [10, 40]}\n")
expect_failure(dataset_vary_key "unknown key 'light.sun_elevation'" ${TRAILBED} dataset "${WORK_DIR}/one_kinect.yaml"
               --frames 4 --vary "${WORK_DIR}/vary_typo.yaml" --out "${WORK_DIR}/out_dataset")

foreach(d out_replay out_unknown out_type out_negative out_broken out_missing out_eval out_eval_kinect out_arc
          out_realism out_dataset)
  if(EXISTS "${WORK_DIR}/${d}")
    message(FATAL_ERROR "bad input left output behind: ${WORK_DIR}/${d}")
  endif()
endforeach()
if(EXISTS "${WORK_DIR}/out.json")
  message(FATAL_ERROR "bad image left output behind: ${WORK_DIR}/out.json")
endif()
