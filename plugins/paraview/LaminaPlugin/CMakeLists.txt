vtk_module_scan(
  MODULE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/LaminaRendering/vtk.module
  REQUEST_MODULES LaminaRendering
  PROVIDES_MODULES modules)
vtk_module_build(MODULES ${modules})
paraview_add_plugin(LaminaPlugin
  VERSION "${PROJECT_VERSION}"
  MODULES LaminaRendering
  XML_DOCUMENTATION OFF)
