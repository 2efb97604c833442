#include "src/app/seams.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "src/app/progress.h"
#include "src/core/error.h"
#include "src/core/hash.h"
#include "src/io/color.h"
#include "src/io/image_input.h"
#include "src/io/texture_system.h"
#include "src/render/renderer.h"
#include "src/scene/shot.h"
#include "src/tools/seams.h"

namespace dermis {

namespace {

/// The subsurface set an object's material puts it in, or "" for a surface material.
std::string set_of(const Shot& shot, uint32_t object) {
  const MaterialDesc& m = shot.materials[size_t(shot.objects[object].material)];
  if (m.type != MaterialType::Subsurface) return "";
  return m.subsurface.set.empty() ? m.name : m.subsurface.set;
}

std::string set_column(const std::string& a, const std::string& b) {
  if (a.empty() && b.empty()) return "-";
  if (a == b) return a;
  return (a.empty() ? "-" : a) + " / " + (b.empty() ? "-" : b);
}

std::string report_path(const SeamsCommand& cmd, const Shot& shot, int frame) {
  if (!cmd.report.empty()) return std::filesystem::absolute(cmd.report).string();
  std::filesystem::path p(frame_path(shot.render.output, frame));
  p.replace_extension(".seams.png");
  return p.string();
}

void apply_overrides(const SeamsCommand& cmd, Shot& shot, int& frame) {
  RenderSettings& r = shot.render;
  if (cmd.spp) r.spp = *cmd.spp;
  if (cmd.width) r.width = *cmd.width;
  if (cmd.height) r.height = *cmd.height;
  frame = cmd.frame ? *cmd.frame : r.frame_start;
  r.frame_start = r.frame_end = frame;
}

struct Row {
  const Seam* seam;
  SeamContrast contrast;
  std::vector<Vec2> points;
  bool visible = false;
};

std::string verdict(const Row& r) {
  if (r.contrast.visible_px < 1) return "hidden";  // out of frame or occluded
  if (!r.contrast.measurable) return "small";      // too few pixels on a side (a silhouette)
  return r.visible ? "VISIBLE" : "seamless";
}

}  // namespace

int run_seams(const SeamsCommand& cmd) {
  try {
    Shot shot = load_shot(cmd.shot);
    int frame = 1;
    apply_overrides(cmd, shot, frame);
    DisplayTransform display(shot.color, shot.path);
    TextureSystem textures(texture_system_options(shot, display.config_path()));
    textures.open_all(shot.materials);
    const std::vector<Material> materials = make_materials(shot.materials, textures.loader());
    auto scene = build_render_scene(
        shot, frame, [](const std::string& p) { return read_image(p); }, materials);
    if (scene->accel.mesh_count() != shot.objects.size())
      throw RenderFailure("internal: the render scene does not have one mesh per object");

    // The seams, before the render (an asset without any stops here).
    const std::vector<SeamMesh> meshes = seam_meshes(*scene);
    const double tolerance = cmd.tolerance * scene_diagonal(meshes);
    const std::vector<Seam> seams = find_seams(meshes, tolerance);
    std::printf("%s: %zu seam%s between objects (boundaries within %.3g scene units)\n", cmd.shot.c_str(), seams.size(),
                seams.size() == 1 ? "" : "s", tolerance);
    if (seams.empty()) return 0;

    Progress progress(fmt::format("frame {}", frame), cmd.quiet);
    // Two independent renders of half the samples each (different seeds): their mean is the
    // image, their difference measures each pixel's noise.
    const int spp = shot.render.spp;
    FrameOptions fo;
    fo.frame = frame;
    fo.threads = cmd.threads;
    fo.on_tile = [&](int d, int t) { progress.update(d, 2 * t); };
    FrameStats s1, s2;
    scene->settings.spp = std::max(1, spp / 2);
    Image first = render_frame(*scene, fo, &s1);
    fo.on_tile = [&](int d, int t) { progress.update(t + d, 2 * t); };
    scene->settings.seed = hash_values(shot.render.seed, 0x5ea35ULL);
    scene->settings.spp = std::max(1, spp - spp / 2);
    Image second = render_frame(*scene, fo, &s2);
    if (std::string e = textures.first_lookup_error(); !e.empty()) throw RenderFailure("texture lookups failed: " + e);
    progress.finish(fmt::format("rendered in {} at {} spp (two independent halves)",
                                format_duration(s1.seconds + s2.seconds), spp));
    Image img = first;
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = 0.5f * (first.pixels[i] + second.pixels[i]);

    // Measure every seam.
    const std::vector<int> ids = object_id_map(*scene, img.width, img.height);
    SeamContrastOptions co;
    co.band = cmd.band;
    std::vector<Row> rows;
    int visible = 0;
    for (const Seam& s : seams) {
      Row r{&s, {}, visible_seam_points(*scene, s, img.width, img.height)};
      SeamContrastOptions so = co;
      so.profile_px = seam_profile_pixels(*scene, s, profile_cut_reach(scene->material(s.a)),
                                          profile_cut_reach(scene->material(s.b)), img.width,
                                          img.height);
      r.contrast = seam_contrast(s, r.points, ids, first, second, so);
      r.visible =
          r.contrast.measurable && std::abs(r.contrast.z) >= cmd.z && std::abs(r.contrast.relative) >= cmd.min_contrast;
      visible += r.visible;
      rows.push_back(std::move(r));
    }

    // The table.
    std::printf("%4s  %-28s %-20s %9s %8s %9s %8s  %s\n", "seam", "objects", "set", "length", "view px", "contrast",
                "z", "verdict");
    for (size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      const Seam& s = *r.seam;
      const std::string objects = shot.objects[s.a].name + " | " + shot.objects[s.b].name;
      const std::string set = set_column(set_of(shot, s.a), set_of(shot, s.b));
      const bool m = r.contrast.measurable;
      const std::string contrast = m ? fmt::format("{:+.2f}%", 100 * r.contrast.relative) : "-";
      const std::string z = m ? fmt::format("{:+.2f}", r.contrast.z) : "-";
      std::printf("%4zu  %-28s %-20s %9.4g %8.0f %9s %8s  %s\n", i + 1, objects.c_str(), set.c_str(), s.length,
                  r.contrast.visible_px, contrast.c_str(), z.c_str(), verdict(r).c_str());
    }

    // The overlay: visible seams in red, seamless ones in green, on the display image.
    Image overlay = img;
    const int a = overlay.channel_index("A");
    for (int y = 0; y < overlay.height; ++y)
      for (int x = 0; x < overlay.width; ++x) overlay.pixel(x, y)[a] = 1.0f;
    for (const Row& r : rows)
      if (r.contrast.measurable && !r.visible) paint_points(overlay, r.points, Rgb(0.0f, 0.6f, 0.0f), 0.5f);
    for (const Row& r : rows)
      if (r.visible) paint_points(overlay, r.points, Rgb(1.0f, 0.0f, 0.0f), 0.75f);
    const std::string png = report_path(cmd, shot, frame);
    write_display_png(png, overlay, display);
    std::printf("%d of %zu seams visible (|z| >= %g and |contrast| >= %g%%); overlay: %s\n", visible, seams.size(),
                cmd.z, 100 * cmd.min_contrast, png.c_str());
    return visible > 0 ? kExitSeamVisible : 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const RenderFailure& e) {
    std::fprintf(stderr, "dermis: seams failed: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dermis: seams failed: %s\n", e.what());
    return 1;
  }
}

}  // namespace dermis
