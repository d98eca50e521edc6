# The simulator side of the bed, one library per layer (docs/architecture.md):
# specs -> scenario; render -> sensors; physics; report; loop; batch; app.
# Which layer may use which is checked at configure time (cmake/TrailLayers.cmake).
add_subdirectory(specs)
add_subdirectory(scenario)
add_subdirectory(render)
add_subdirectory(sensors)
add_subdirectory(physics)
add_subdirectory(report)
add_subdirectory(loop)
add_subdirectory(batch)
add_subdirectory(app)
