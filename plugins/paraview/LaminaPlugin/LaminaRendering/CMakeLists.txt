vtk_module_add_module(LaminaRendering
  FORCE_STATIC
  CLASSES vtkLaminaVolumeMapper vtkLaminaVolumeRepresentation
  SOURCES host_renderer.cpp
  PRIVATE_HEADERS host_renderer.h)
vtk_module_link(LaminaRendering PRIVATE lamina_render)
paraview_add_server_manager_xmls(XMLS LaminaRepresentation.xml)
