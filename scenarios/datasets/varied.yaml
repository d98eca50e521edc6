# The keys each world of a data set draws anew (`trailbed dataset --vary`):
# the sweep's syntax, a range drawn uniformly or one of the values with
# equal chance. Light from low winter sun to noon, clear to broken cloud
# to overcast, summer, winter and spring, faded to crisp treads, the
# camera's height and tilt,
# its vignetting and sensor noise.
vary:
  - {key: light.sun_elevation_deg, range: [8, 65]}
  - {key: light.sun_azimuth_deg, range: [0, 360]}
  - {key: light.cloud_cover, range: [0, 0.9]}
  - {key: world.season, values: [summer, summer, winter, spring]}
  - {key: world.appearance.tread_contrast, range: [0.5, 1]}
  - {key: world.appearance.texture_contrast, range: [0.2, 0.5]}
  - {key: camera.pitch_deg, range: [8, 24]}
  - {key: camera.position_m, values: ["[0.45, 0, 0.8]", "[0.45, 0, 1.0]", "[0.45, 0, 1.2]"]}
  - {key: camera.effects.vignetting, range: [0.1, 0.4]}
  - {key: camera.effects.full_well_electrons, range: [3000, 20000]}
# Fixed in every world: a daylight sky model, so cloud cover means what it says.
overrides:
  light: {sky_model: preetham}
