#include "src/app/batch.h"

#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "src/app/progress.h"
#include "src/core/error.h"
#include "src/core/version.h"
#include "src/io/color.h"
#include "src/io/exr_output.h"
#include "src/io/image_input.h"
#include "src/render/renderer.h"
#include "src/scene/shot.h"

namespace dermis {

namespace {

std::string preview_path(const std::string& exr) {
  std::filesystem::path p(exr);
  p.replace_extension(".png");
  return p.string();
}

void apply_overrides(const RenderCommand& cmd, Shot& shot) {
  RenderSettings& r = shot.render;
  if (cmd.output) r.output = std::filesystem::absolute(*cmd.output).string();
  if (cmd.spp) r.spp = *cmd.spp;
  if (cmd.width) r.width = *cmd.width;
  if (cmd.height) r.height = *cmd.height;
  if (cmd.frame_start) r.frame_start = *cmd.frame_start;
  if (cmd.frame_end) r.frame_end = *cmd.frame_end;
  if (cmd.seed) r.seed = *cmd.seed;
}

}  // namespace

int run_render(const RenderCommand& cmd) {
  try {
    Shot shot = load_shot(cmd.shot);
    apply_overrides(cmd, shot);
    // Validate the colour pipeline before spending time on a render.
    DisplayTransform display(shot.color);
    auto load_image = [](const std::string& p) { return read_image(p); };
    // Materials (and their textures) once per shot; geometry per frame.
    std::vector<Material> materials = make_materials(shot.materials, {});
    // A static shot is built once; an animated one per frame (its geometry at the shutter).
    bool animated = shot_is_animated(shot);
    std::unique_ptr<RenderScene> scene;
    int nframes = shot.render.frame_end - shot.render.frame_start + 1;
    for (int f = shot.render.frame_start; f <= shot.render.frame_end; ++f) {
      std::string label = nframes > 1 ? fmt::format("frame {} ({}/{})", f, f - shot.render.frame_start + 1, nframes)
                                      : fmt::format("frame {}", f);
      if (!scene || animated) scene = build_render_scene(shot, f, load_image, materials);
      Progress progress(label, cmd.quiet);
      FrameOptions fo;
      fo.frame = f;
      fo.threads = cmd.threads;
      fo.on_tile = [&](int d, int t) { progress.update(d, t); };
      FrameStats stats;
      Image img = render_frame(*scene, fo, &stats);
      std::string out = frame_path(shot.render.output, f);
      ExrMetadata md;
      md.software = std::string("Dermis ") + kVersion;
      md.spp = shot.render.spp;
      md.render_seconds = stats.seconds;
      md.world_to_camera = scene->camera->world_to_camera();
      md.world_to_ndc = scene->camera->world_to_ndc();
      md.world_to_camera_open = scene->camera->world_to_camera(0);
      md.world_to_camera_close = scene->camera->world_to_camera(1);
      md.shutter = {scene->camera->interval().open - float(f), scene->camera->interval().close - float(f)};
      md.extra.push_back({"dermis:shot", shot.path});
      md.extra.push_back({"dermis:seed", std::to_string(shot.render.seed)});
      md.extra.push_back({"dermis:frame", std::to_string(f)});
      write_exr(out, img, md);
      std::string png;
      if (cmd.preview) {
        png = preview_path(out);
        // Previews are opaque so that the environment shows as it lights the shot; the
        // EXR keeps the coverage alpha for compositing.
        Image preview = img;
        for (int y = 0; y < preview.height; ++y)
          for (int x = 0; x < preview.width; ++x) preview.pixel(x, y)[3] = 1.0f;
        write_display_png(png, preview, display);
      }
      progress.finish(fmt::format("done in {}: {:.2f} Mrays/s, wrote {}{}", format_duration(stats.seconds),
                                  double(stats.rays) / stats.seconds * 1e-6, out, png.empty() ? "" : " and " + png));
    }
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const RenderFailure& e) {
    std::fprintf(stderr, "dermis: render failed: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dermis: render failed: %s\n", e.what());
    return 1;
  }
}

}  // namespace dermis
