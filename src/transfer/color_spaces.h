// Colour spaces as VTK converts and interpolates them (vtkMath,
// vtkColorTransferFunction): HSV, CIELAB, the diverging (Moreland) map and
// VTK's CIEDE2000 path. RGB in [0, 1]; HSV hue in [0, 1).
#pragma once

#include <glm/vec3.hpp>

namespace lamina {

glm::dvec3 rgb_to_hsv(const glm::dvec3& rgb);
glm::dvec3 hsv_to_rgb(const glm::dvec3& hsv);
glm::dvec3 rgb_to_lab(const glm::dvec3& rgb);
glm::dvec3 lab_to_rgb(const glm::dvec3& lab);
// The diverging map between two colours at s in [0, 1] (through Msh space,
// with VTK's white midpoint for distant saturated colours).
glm::dvec3 interpolate_diverging(double s, const glm::dvec3& rgb1, const glm::dvec3& rgb2);
// HSV hues taken the short way round the circle (VTK's HSVWrap).
void wrap_hues(glm::dvec3& hsv1, glm::dvec3& hsv2);
// VTK_CTF_LAB_CIEDE2000: the colour at s along the shortest CIEDE2000 path
// on a 17^3 RGB grid from rgb1 to rgb2, in 8-bit channels.
glm::dvec3 interpolate_ciede2000(double s, const glm::dvec3& rgb1, const glm::dvec3& rgb2);

}  // namespace lamina
