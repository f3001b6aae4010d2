#include "render/renderer.h"

#include <algorithm>
#include <cstring>
#include <dlfcn.h>
#include <mutex>

#include <mujoco/mujoco.h>

#include "envs/mujoco_env.h"

namespace caerl::render {

namespace {

// OSMesa's entry points, resolved from libOSMesa.so.8 at run time: a machine without Mesa still
// runs everything but rendering. The library is opened RTLD_GLOBAL so that MuJoCo's GL loader
// finds OSMesaGetProcAddress among the process's symbols.
struct OsMesa {
  using Context = void*;
  Context (*create)(unsigned format, int depth_bits, int stencil_bits, int accum_bits, Context share) = nullptr;
  unsigned char (*make_current)(Context ctx, void* buffer, unsigned type, int width, int height) = nullptr;
  void (*destroy)(Context ctx) = nullptr;
  std::string error;  // why it could not be loaded
};

constexpr unsigned kOsMesaRgba = 0x1908;      // OSMESA_RGBA (= GL_RGBA)
constexpr unsigned kGlUnsignedByte = 0x1401;  // GL_UNSIGNED_BYTE

const OsMesa& osmesa() {
  static OsMesa api;
  static std::once_flag once;
  std::call_once(once, [] {
    void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_GLOBAL);
    if (lib == nullptr) {
      api.error = dlerror();
      return;
    }
    api.create = reinterpret_cast<decltype(api.create)>(dlsym(lib, "OSMesaCreateContextExt"));
    api.make_current = reinterpret_cast<decltype(api.make_current)>(dlsym(lib, "OSMesaMakeCurrent"));
    api.destroy = reinterpret_cast<decltype(api.destroy)>(dlsym(lib, "OSMesaDestroyContext"));
    if (api.create == nullptr || api.make_current == nullptr || api.destroy == nullptr) {
      api.error = "libOSMesa.so.8 lacks the OSMesa context functions";
      api.create = nullptr;
    }
  });
  if (api.create == nullptr) {
    throw Unavailable("offscreen rendering needs Mesa's OSMesa (libOSMesa.so.8: " + api.error +
                      "); install the Debian package libosmesa6 (./scripts/setup.sh does)");
  }
  return api;
}

double median(std::vector<double> v) {
  // numpy's median: the mean of the two middle values for an even count
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  if (n == 0) return 0.0;
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::vector<std::string> camera_names(const mjModel* m) {
  std::vector<std::string> names;
  for (int i = 0; i < m->ncam; ++i) {
    const char* n = mj_id2name(m, mjOBJ_CAMERA, i);
    names.emplace_back(n != nullptr ? n : "");
  }
  return names;
}

struct Renderer::Impl {
  envs::ModelPtr model;  // the env's model with the offscreen buffer sized to the frame
  OsMesa::Context gl = nullptr;
  std::vector<unsigned char> window;  // the (unused) default framebuffer OSMesa draws into
  mjvScene scene{};
  mjvCamera cam{};
  mjvOption opt{};
  mjrContext con{};
  bool scene_made = false, context_made = false;
  bool free_placed = false;  // the free camera's lookat set from the first frame
  FreeCamera free;
  int width = 0, height = 0;
  std::string camera_text;
  std::vector<std::uint8_t> flipped, pixels;

  ~Impl() {
    if (gl != nullptr) osmesa().make_current(gl, window.data(), kGlUnsignedByte, 1, 1);
    if (context_made) mjr_freeContext(&con);
    if (scene_made) mjv_freeScene(&scene);
    if (gl != nullptr) osmesa().destroy(gl);
  }
  void make_current() const {
    CAERL_CHECK(osmesa().make_current(gl, const_cast<unsigned char*>(window.data()), kGlUnsignedByte, 1, 1),
                "OSMesa: cannot make the rendering context current");
  }
};

Renderer::Renderer(const mjModel* model, const RenderSettings& s) : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  CAERL_CHECK(s.width >= 1 && s.width <= kMaxFrameSide && s.height >= 1 && s.height <= kMaxFrameSide, "frame size ",
              s.width, "x", s.height, ": each side must be 1..", kMaxFrameSide, " pixels");
  // the camera first: a bad name is the user's, whatever the machine has
  int camid = -1;
  if (s.camera.empty()) {
    camid = mj_name2id(model, mjOBJ_CAMERA, "track");
  } else if (s.camera != "free") {
    camid = mj_name2id(model, mjOBJ_CAMERA, s.camera.c_str());
    if (camid < 0) {
      std::string known = "free";
      for (const auto& n : camera_names(model)) known += ", " + n;
      throw Error("camera '" + s.camera + "': the model has no such camera (cameras: " + known + ")");
    }
  }
  const OsMesa& api = osmesa();
  r.width = s.width;
  r.height = s.height;
  envs::install_mujoco_handlers();
  r.model.reset(mj_copyModel(nullptr, model));
  mjModel* m = r.model.get();
  m->vis.global.offwidth = std::max(m->vis.global.offwidth, s.width);
  m->vis.global.offheight = std::max(m->vis.global.offheight, s.height);
  if (s.samples >= 0) m->vis.quality.offsamples = s.samples;

  r.window.assign(4, 0);
  r.gl = api.create(kOsMesaRgba, 24, 8, 0, nullptr);
  if (r.gl == nullptr) throw Unavailable("OSMesa: cannot create a rendering context");
  r.make_current();
  mjv_defaultScene(&r.scene);
  mjv_defaultCamera(&r.cam);
  mjv_defaultOption(&r.opt);
  mjr_defaultContext(&r.con);
  mjv_makeScene(m, &r.scene, 1000);
  r.scene_made = true;
  mjr_makeContext(m, &r.con, s.width >= 720 ? mjFONTSCALE_150 : mjFONTSCALE_100);
  r.context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &r.con);
  CAERL_CHECK(r.con.currentBuffer == mjFB_OFFSCREEN && r.con.offWidth >= s.width && r.con.offHeight >= s.height,
              "OSMesa: no offscreen buffer of ", s.width, "x", s.height);

  if (camid >= 0) {
    r.cam.type = mjCAMERA_FIXED;
    r.cam.fixedcamid = camid;
    r.camera_text = std::string(mj_id2name(m, mjOBJ_CAMERA, camid)) + " (the model's camera)";
  } else {
    r.cam.type = mjCAMERA_FREE;
    r.cam.fixedcamid = -1;
    r.free = s.free;
    r.cam.distance = s.free.distance >= 0.0 ? s.free.distance : m->stat.extent;
    r.cam.azimuth = s.free.azimuth;
    r.cam.elevation = s.free.elevation;
    r.camera_text = "free";
  }
  r.pixels.resize(static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height) * 3);
  r.flipped.resize(r.pixels.size());
}

Renderer::~Renderer() = default;

int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }
std::string Renderer::camera() const { return impl_->camera_text; }

const std::vector<std::uint8_t>& Renderer::render(const mjData* d, const std::string& labels,
                                                  const std::string& values) {
  Impl& r = *impl_;
  const mjModel* m = r.model.get();
  r.make_current();
  if (r.cam.type == mjCAMERA_FREE && !r.free_placed) {
    for (int k = 0; k < 3; ++k) {
      if (r.free.has_lookat) {
        r.cam.lookat[k] = r.free.lookat[k];
        continue;
      }
      std::vector<double> v(static_cast<std::size_t>(m->ngeom));
      for (int g = 0; g < m->ngeom; ++g) v[static_cast<std::size_t>(g)] = d->geom_xpos[3 * g + k];
      r.cam.lookat[k] = median(std::move(v));
    }
    r.free_placed = true;
  }
  mjv_updateScene(m, const_cast<mjData*>(d), &r.opt, nullptr, &r.cam, mjCAT_ALL, &r.scene);
  const mjrRect viewport{0, 0, r.width, r.height};
  mjr_render(viewport, &r.scene, &r.con);
  if (!labels.empty()) mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, labels.c_str(), values.c_str(), &r.con);
  mjr_readPixels(r.flipped.data(), nullptr, viewport, &r.con);
  const std::size_t row = static_cast<std::size_t>(r.width) * 3;
  for (int y = 0; y < r.height; ++y) {
    std::memcpy(r.pixels.data() + static_cast<std::size_t>(y) * row,
                r.flipped.data() + static_cast<std::size_t>(r.height - 1 - y) * row, row);
  }
  return r.pixels;
}

}  // namespace caerl::render
