// The camera of docs/spec.md section 4.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec4.hpp>

#include "lamina/geometry/camera.h"

namespace lamina {
namespace {

constexpr double kEps = 1e-12;

void expect_vec_near(const glm::dvec3& a, const glm::dvec3& b, double tolerance = kEps) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

const Box kBox{glm::dvec3(-1.0, 2.0, 0.0), glm::dvec3(3.0, 4.0, 10.0)};

Camera camera_at(double azimuth, double elevation, bool perspective = false, double zoom = 1) {
  return make_camera(kBox, {.azimuth = azimuth, .elevation = elevation, .zoom = zoom, .perspective = perspective,
                            .width = 64, .height = 48});
}

TEST(CameraTest, DefaultLooksDownMinusZWithRightXUpY) {
  for (bool perspective : {false, true}) {
    const Camera c = camera_at(0, 0, perspective);
    expect_vec_near(c.center, kBox.center());
    expect_vec_near(c.forward, {0, 0, -1});
    expect_vec_near(c.right, {1, 0, 0});
    expect_vec_near(c.up, {0, 1, 0});
    const glm::dvec3 to_eye = c.eye - c.center;
    EXPECT_GT(to_eye.z, 0);
    EXPECT_NEAR(to_eye.x, 0, kEps);
    EXPECT_NEAR(to_eye.y, 0, kEps);
  }
}

TEST(CameraTest, Azimuth90PutsTheEyeOnPlusX) {
  const Camera c = camera_at(90, 0, true);
  const glm::dvec3 to_eye = glm::normalize(c.eye - c.center);
  expect_vec_near(to_eye, {1, 0, 0});
  expect_vec_near(c.forward, {-1, 0, 0});
  // Counter-clockwise seen from +Y: +X turns to -Z.
  expect_vec_near(c.right, {0, 0, -1});
  expect_vec_near(c.up, {0, 1, 0});
}

TEST(CameraTest, PositiveElevationRaisesTheEye) {
  const Camera c = camera_at(0, 30, true);
  const glm::dvec3 to_eye = glm::normalize(c.eye - c.center);
  expect_vec_near(to_eye, {0, std::sin(glm::radians(30.0)), std::cos(glm::radians(30.0))});
  EXPECT_LT(c.forward.y, 0) << "a raised eye looks down";
  expect_vec_near(c.right, {1, 0, 0});
  // Up is re-orthogonalised: perpendicular to forward and right, tilted back.
  EXPECT_NEAR(glm::dot(c.up, c.forward), 0, kEps);
  EXPECT_NEAR(glm::dot(c.up, c.right), 0, kEps);
  EXPECT_GT(c.up.y, 0);
  EXPECT_LT(c.up.z, 0);
}

TEST(CameraTest, Elevation90LooksStraightDown) {
  const Camera c = camera_at(0, 90);
  expect_vec_near(c.forward, {0, -1, 0});
  expect_vec_near(c.right, {1, 0, 0});
  expect_vec_near(c.up, {0, 0, -1});
  EXPECT_GT(c.eye.y, kBox.max.y);
}

TEST(CameraTest, AzimuthThenElevation) {
  // Azimuth 90 then elevation 45: eye on the +X side, raised by 45 degrees,
  // right still the azimuth-rotated -Z.
  const Camera c = camera_at(90, 45, true);
  const double s = std::sqrt(0.5);
  expect_vec_near(glm::normalize(c.eye - c.center), {s, s, 0});
  expect_vec_near(c.right, {0, 0, -1});
  expect_vec_near(c.up, {-s, s, 0});
}

TEST(CameraTest, FramesAreOrthonormalAndRightHanded) {
  for (double az : {-170.0, -35.0, 0.0, 12.5, 90.0, 200.0})
    for (double el : {-89.0, -20.0, 0.0, 45.0, 89.0}) {
      const Camera c = camera_at(az, el);
      EXPECT_NEAR(glm::length(c.forward), 1, kEps);
      EXPECT_NEAR(glm::length(c.right), 1, kEps);
      EXPECT_NEAR(glm::length(c.up), 1, kEps);
      EXPECT_NEAR(glm::dot(c.forward, c.right), 0, kEps);
      EXPECT_NEAR(glm::dot(c.forward, c.up), 0, kEps);
      // right x up = -forward: the camera looks down its -z.
      expect_vec_near(glm::cross(c.right, c.up), -c.forward, 1e-12);
      // The eye sits on the line through the centre along forward.
      expect_vec_near(glm::normalize(c.center - c.eye), c.forward, 1e-12);
    }
}

TEST(CameraTest, PerspectiveDistanceAndOrthographicHeight) {
  const double r = kBox.radius();
  EXPECT_NEAR(r, 0.5 * std::sqrt(16.0 + 4.0 + 100.0), kEps);
  for (double zoom : {0.5, 1.0, 3.0}) {
    const Camera p = camera_at(20, 10, true, zoom);
    EXPECT_NEAR(glm::length(p.eye - p.center), r / std::sin(glm::radians(15.0)) / zoom, 1e-9);
    EXPECT_NEAR(p.half_height, std::tan(glm::radians(15.0)), kEps);
    const Camera o = camera_at(20, 10, false, zoom);
    EXPECT_NEAR(o.half_height, r / zoom, kEps);
    // The orthographic ray origins lie outside the bounding sphere.
    EXPECT_GT(glm::length(o.eye - o.center), r);
  }
}

TEST(CameraTest, PerspectiveFrustumFitsTheBoundingSphereAtZoom1) {
  // At zoom 1 the sphere of radius R touches the top and bottom frustum planes.
  const Camera c = camera_at(0, 0, true);
  const Ray top = camera_ray(c, c.width / 2.0, 0.0);
  const glm::dvec3 to_center = c.center - top.origin;
  const double distance_to_ray = glm::length(to_center - glm::dot(to_center, top.direction) * top.direction);
  EXPECT_NEAR(distance_to_ray, kBox.radius(), 1e-9);
}

TEST(CameraTest, PixelCentres) {
  const Camera o = camera_at(0, 0);
  // Ortho: pixel (i, j) centre sits at u = ((i + 0.5) / w * 2 - 1) * h * aspect right of the axis.
  for (int i : {0, 10, 63})
    for (int j : {0, 20, 47}) {
      const Ray ray = camera_ray(o, i + 0.5, j + 0.5);
      expect_vec_near(ray.direction, o.forward);
      const glm::dvec3 offset = ray.origin - o.eye;
      const double u = ((i + 0.5) / o.width * 2 - 1) * o.half_height * o.aspect();
      const double v = (1 - (j + 0.5) / o.height * 2) * o.half_height;
      EXPECT_NEAR(glm::dot(offset, o.right), u, 1e-12);
      EXPECT_NEAR(glm::dot(offset, o.up), v, 1e-12);
      EXPECT_NEAR(glm::dot(offset, o.forward), 0, 1e-12);
    }
  // Row 0 is the top of the picture, column 0 its left.
  const Ray top_left = camera_ray(o, 0.5, 0.5);
  EXPECT_LT(top_left.origin.x, o.center.x);
  EXPECT_GT(top_left.origin.y, o.center.y);

  const Camera p = camera_at(0, 0, true);
  const Ray centre = camera_ray(p, p.width / 2.0, p.height / 2.0);
  expect_vec_near(centre.origin, p.eye);
  expect_vec_near(centre.direction, p.forward);
  const Ray corner = camera_ray(p, 0.5, 0.5);
  EXPECT_NEAR(glm::length(corner.direction), 1, kEps);
  // The direction through (u, v, -1) in camera space.
  const double u = (0.5 / p.width * 2 - 1) * p.half_height * p.aspect();
  const double v = (1 - 0.5 / p.height * 2) * p.half_height;
  expect_vec_near(corner.direction, glm::normalize(p.forward + u * p.right + v * p.up));
  EXPECT_LT(corner.direction.x, 0);
  EXPECT_GT(corner.direction.y, 0);
}

// Pixel coordinates (x right, y down, in pixels) of a world point.
glm::dvec2 project_to_pixel(const Camera& c, const glm::dmat4& projection, const glm::dvec3& p) {
  const glm::dvec4 clip = projection * view_matrix(c) * glm::dvec4(p, 1.0);
  const glm::dvec2 ndc = glm::dvec2(clip) / clip.w;
  return {(ndc.x + 1) / 2 * c.width, (1 - ndc.y) / 2 * c.height};
}

TEST(CameraTest, MatricesProjectRaysBackToTheirPixels) {
  for (bool perspective : {false, true})
    for (double az : {0.0, 37.0, -120.0})
      for (double el : {0.0, 25.0, -60.0}) {
        const Camera c = camera_at(az, el, perspective, 1.3);
        const glm::dmat4 projection = projection_matrix(c, 0.1, 100.0);
        const glm::dvec2 centre = project_to_pixel(c, projection, c.center);
        EXPECT_NEAR(centre.x, c.width / 2.0, 1e-9);
        EXPECT_NEAR(centre.y, c.height / 2.0, 1e-9);
        for (const glm::dvec2 px : {glm::dvec2(0.5, 0.5), glm::dvec2(63.5, 10.5), glm::dvec2(17.25, 40.75)})
          for (double t : {5.0, 20.0, 40.0}) {
            const Ray ray = camera_ray(c, px.x, px.y);
            const glm::dvec2 back = project_to_pixel(c, projection, ray.at(t));
            EXPECT_NEAR(back.x, px.x, 1e-8) << perspective << " " << az << " " << el;
            EXPECT_NEAR(back.y, px.y, 1e-8) << perspective << " " << az << " " << el;
          }
      }
}

TEST(CameraTest, ProjectionDepthRange) {
  for (bool perspective : {false, true}) {
    const Camera c = camera_at(10, 10, perspective);
    const glm::dmat4 m = projection_matrix(c, 2.0, 50.0) * view_matrix(c);
    for (const auto& [distance, ndc_z] : {std::pair{2.0, -1.0}, std::pair{50.0, 1.0}}) {
      const glm::dvec4 clip = m * glm::dvec4(c.eye + distance * c.forward, 1.0);
      EXPECT_NEAR(clip.z / clip.w, ndc_z, 1e-9);
    }
  }
}

TEST(CameraTest, TransformCameraMovesRaysIntoTheNewFrame) {
  // A rotation about an oblique axis, and a mirror (det -1), as a volume's direction matrix may be.
  const glm::dmat3 rotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1, 2, 3))));
  const glm::dmat3 mirror(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0));
  const glm::dvec3 translation(5, -2, 7);
  for (bool perspective : {false, true})
    for (const glm::dmat3& m : {rotation, mirror}) {
      const Camera world = camera_at(30, 20, perspective);
      const Camera local = transform_camera(world, m, translation);
      for (const glm::dvec2 px : {glm::dvec2(0.5, 0.5), glm::dvec2(40.0, 30.0)}) {
        const Ray a = camera_ray(world, px.x, px.y);
        const Ray b = camera_ray(local, px.x, px.y);
        expect_vec_near(b.origin, m * (a.origin - translation), 1e-12);
        expect_vec_near(b.direction, m * a.direction, 1e-12);
      }
      // Matrices in the new frame still project its rays to their pixels.
      const glm::dmat4 projection = projection_matrix(local, 0.1, 100.0);
      const Ray ray = camera_ray(local, 12.5, 7.5);
      const glm::dvec2 back = project_to_pixel(local, projection, ray.at(15.0));
      EXPECT_NEAR(back.x, 12.5, 1e-8);
      EXPECT_NEAR(back.y, 7.5, 1e-8);
    }
}

TEST(CameraTest, DegenerateRadiusStillGivesACamera) {
  const Camera c = make_camera(glm::dvec3(1, 2, 3), 0.0, {.perspective = true});
  EXPECT_TRUE(std::isfinite(c.eye.x) && std::isfinite(c.eye.y) && std::isfinite(c.eye.z));
  EXPECT_GT(glm::length(c.eye - c.center), 0);
}

}  // namespace
}  // namespace lamina
