// Ray rate of the path tracer against a bare Embree loop tracing the same rays.
//
//   bench_ray_rate [SHOT.json] [--res WxH] [--spp N] [--threads N]
//
// 1. renders the shot (all threads), counting every closest-hit and shadow ray;
// 2. renders it again on one thread, recording each ray;
// 3. builds a fresh Embree scene from the same triangles and traces the recorded rays
//    with rtcIntersect1 / rtcOccluded1 in a TBB loop on the same threads;
// and prints both rates and their ratio, measured in the same run.
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "geometry/embree_instance.h"
#include "src/core/version.h"
#include "src/io/image_input.h"
#include "src/render/renderer.h"
#include "src/scene/shot.h"

using namespace dermis;
using Clock = std::chrono::steady_clock;

static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct BareScene {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  std::vector<RTCScene> children;
  /// The same geometry as the render's: every mesh with its deformation steps, and an
  /// instanced (rigidly moving) object as an instance of its object-space mesh with the same
  /// quaternion steps, so that the bare loop pays for motion as the render does.
  explicit BareScene(const Accel& accel) {
    for (size_t m = 0; m < accel.mesh_count(); ++m) {
      const TriangleMesh& mesh = accel.mesh(uint32_t(m));
      const std::vector<Trs>& steps = accel.instance_steps(uint32_t(m));
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      const size_t nsteps = mesh.time_steps();
      if (nsteps > 1) rtcSetGeometryTimeStepCount(g, unsigned(nsteps));
      for (size_t k = 0; k < nsteps; ++k) {
        const std::vector<Vec3>& ps = mesh.step_positions(k);
        auto* v = static_cast<float*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, unsigned(k), RTC_FORMAT_FLOAT3, 12, ps.size()));
        std::memcpy(v, ps.data(), ps.size() * 12);
      }
      auto* i = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, mesh.triangle_count()));
      std::memcpy(i, mesh.indices.data(), mesh.indices.size() * 4);
      rtcCommitGeometry(g);
      if (steps.empty()) {
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        continue;
      }
      RTCScene child = rtcNewScene(device);
      rtcAttachGeometry(child, g);
      rtcReleaseGeometry(g);
      rtcCommitScene(child);
      children.push_back(child);
      RTCGeometry inst = make_embree_instance(device, child, steps);
      rtcAttachGeometry(scene, inst);
      rtcReleaseGeometry(inst);
    }
    rtcCommitScene(scene);
  }
  ~BareScene() {
    rtcReleaseScene(scene);
    for (RTCScene c : children) rtcReleaseScene(c);
    rtcReleaseDevice(device);
  }
};

int main(int argc, char** argv) {
  std::string shot_path = std::string(kSourceDir) + "/examples/01_demo/shot.json";
  int w = 320, h = 180, spp = 16, threads = 0;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--res" && i + 1 < argc)
      std::sscanf(argv[++i], "%dx%d", &w, &h);
    else if (a == "--spp" && i + 1 < argc)
      spp = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else
      shot_path = a;
  }
  try {
    Shot shot = load_shot(shot_path);
    shot.render.width = w;
    shot.render.height = h;
    shot.render.spp = spp;
    auto scene = build_render_scene(shot, shot.render.frame_start, [](const std::string& p) { return read_image(p); });
    int nt = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
    std::printf("scene %s: %zu triangles, %dx%d, %d spp, %d threads\n", shot_path.c_str(), scene->triangle_count, w, h,
                spp, nt);

    FrameOptions fo;
    fo.threads = nt;
    FrameStats st;
    render_frame(*scene, fo, &st);
    double dermis_rate = double(st.rays) / st.seconds;

    std::vector<RayRecord> log;
    log.reserve(st.rays);
    scene->accel.set_ray_log(&log);
    FrameOptions one;
    one.threads = 1;
    render_frame(*scene, one);
    scene->accel.set_ray_log(nullptr);

    BareScene bare(scene->accel);
    size_t shadow = 0;
    for (const auto& r : log) shadow += r.shadow;
    tbb::task_arena arena(nt);
    auto t0 = Clock::now();
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, log.size(), 4096), [&](const tbb::blocked_range<size_t>& rg) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        for (size_t k = rg.begin(); k != rg.end(); ++k) {
          const Ray& r = log[k].ray;
          RTCRayHit rh;
          rh.ray = {r.o.x, r.o.y, r.o.z, r.tmin, r.d.x, r.d.y, r.d.z, r.time, r.tmax, 0xffffffffu, 0, 0};
          if (log[k].shadow) {
            rtcOccluded1(bare.scene, &ctx, &rh.ray);
          } else {
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(bare.scene, &ctx, &rh);
          }
        }
      });
    });
    double bare_s = seconds_since(t0);
    double bare_rate = double(log.size()) / bare_s;
    std::printf("dermis path tracer : %10.0f rays in %7.3f s = %6.2f Mrays/s (%.1f%% shadow rays)\n", double(st.rays),
                st.seconds, dermis_rate * 1e-6, 100.0 * double(shadow) / double(log.size()));
    std::printf("bare Embree loop   : %10zu rays in %7.3f s = %6.2f Mrays/s (same rays, same threads)\n", log.size(),
                bare_s, bare_rate * 1e-6);
    std::printf("ratio dermis / bare Embree = %.3f\n", dermis_rate / bare_rate);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
