// Renders the Marschner-Lobb phantom with the installed lamina, checks it
// against the CPU reference and writes the PNG named by argv[1].
#include <cstdio>
#include <memory>

#include <lamina/render/render_session.h>
#include <lamina/volume/phantoms.h>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  try {
    auto volume = std::make_shared<const lamina::Volume>(lamina::make_phantom("marschner-lobb"));
    const lamina::TransferFunction tf = lamina::resolve_transfer_function("iso", *volume);
    lamina::FrameParams params;
    params.camera.width = params.camera.height = 64;
    params.camera.azimuth = 30;
    params.render.sample_distance = 0.25;
    lamina::RenderSession session;
    const lamina::Frame frame = session.render(volume, tf, params);
    params.mode = lamina::RenderMode::reference;
    const lamina::Frame truth = session.render(volume, tf, params);
    const double rmse = lamina::compare_images(frame.image, truth.image).rmse;
    const double covered = lamina::covered_fraction(frame.image);
    lamina::write_png(argv[1], frame.image, glm::vec3(0.0f));
    std::printf("%s on %s: covered %.3f, RMSE against the reference %.5f\n",
                std::string(lamina::to_string(frame.mode)).c_str(), session.context().gl_renderer().c_str(), covered,
                rmse);
    return covered > 0.05 && rmse < 0.02 ? 0 : 1;
  } catch (const lamina::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
