// Our MJCF models against Gymnasium's reference copies (../shared/reference, when present):
// the compiled models agree (dynamics and what rendering reads), and 1000-step rollouts agree
// to 1e-9. Without the reference
// directory the test reports that it skipped (ctest: "Skipped").
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <mujoco/mujoco.h>

#include "envs/assets.h"
#include "envs/mujoco_env.h"
#include "envs/registry.h"
#include "support/env_helpers.h"
#include "support/skip.h"

using namespace caerl;
namespace fs = std::filesystem;

namespace {

std::string reference_dir() {
  if (const char* e = std::getenv("CAERL_REFERENCE_DIR"); e && *e) return e;
  return CAERL_DEFAULT_REFERENCE_DIR;
}

double max_diff(const mjtNum* a, const mjtNum* b, long n) {
  double d = 0;
  for (long i = 0; i < n; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

template <class T>
bool same_ints(const T* a, const T* b, long n) {
  for (long i = 0; i < n; ++i) {
    if (a[i] != b[i]) return false;
  }
  return true;
}

void compare_models(const mjModel* ours, const mjModel* ref) {
  REQUIRE(ours->nq == ref->nq);
  REQUIRE(ours->nv == ref->nv);
  REQUIRE(ours->nu == ref->nu);
  REQUIRE(ours->nbody == ref->nbody);
  REQUIRE(ours->njnt == ref->njnt);
  REQUIRE(ours->ngeom == ref->ngeom);
  CHECK(ours->opt.timestep == ref->opt.timestep);
  CHECK(ours->opt.integrator == ref->opt.integrator);
  CHECK(max_diff(ours->opt.gravity, ref->opt.gravity, 3) == 0.0);
#define CAERL_FIELD(name, count)                                               \
  {                                                                            \
    INFO(#name);                                                               \
    CHECK(max_diff(ours->name, ref->name, static_cast<long>(count)) <= 1e-12); \
  }
  CAERL_FIELD(qpos0, ours->nq)
  CAERL_FIELD(body_mass, ours->nbody)
  CAERL_FIELD(body_inertia, 3 * ours->nbody)
  CAERL_FIELD(body_pos, 3 * ours->nbody)
  CAERL_FIELD(body_quat, 4 * ours->nbody)
  CAERL_FIELD(body_ipos, 3 * ours->nbody)
  CAERL_FIELD(body_iquat, 4 * ours->nbody)
  CAERL_FIELD(geom_size, 3 * ours->ngeom)
  CAERL_FIELD(geom_pos, 3 * ours->ngeom)
  CAERL_FIELD(geom_quat, 4 * ours->ngeom)
  CAERL_FIELD(geom_friction, 3 * ours->ngeom)
  CAERL_FIELD(geom_margin, ours->ngeom)
  CAERL_FIELD(geom_solref, mjNREF * ours->ngeom)
  CAERL_FIELD(geom_solimp, mjNIMP * ours->ngeom)
  CAERL_FIELD(jnt_range, 2 * ours->njnt)
  CAERL_FIELD(jnt_pos, 3 * ours->njnt)
  CAERL_FIELD(jnt_axis, 3 * ours->njnt)
  CAERL_FIELD(dof_damping, ours->nv)
  CAERL_FIELD(dof_armature, ours->nv)
  CAERL_FIELD(jnt_stiffness, ours->njnt)
  CAERL_FIELD(actuator_gear, 6 * ours->nu)
  CAERL_FIELD(actuator_ctrlrange, 2 * ours->nu)
#undef CAERL_FIELD
  CHECK(same_ints(ours->jnt_type, ref->jnt_type, ours->njnt));
  CHECK(same_ints(ours->jnt_limited, ref->jnt_limited, ours->njnt));
  CHECK(same_ints(ours->geom_type, ref->geom_type, ours->ngeom));
  CHECK(same_ints(ours->geom_contype, ref->geom_contype, ours->ngeom));
  CHECK(same_ints(ours->geom_conaffinity, ref->geom_conaffinity, ours->ngeom));
  CHECK(same_ints(ours->geom_condim, ref->geom_condim, ours->ngeom));
  CHECK(same_ints(ours->body_parentid, ref->body_parentid, ours->nbody));
  CHECK(same_ints(ours->actuator_trnid, ref->actuator_trnid, 2 * ours->nu));
  CHECK(same_ints(ours->actuator_ctrllimited, ref->actuator_ctrllimited, ours->nu));
}

// what rendering reads (Gymnasium's rgb_array look): materials, textures, the light, the track
// camera, the <visual> settings and every geom's colour
void compare_visuals(const mjModel* ours, const mjModel* ref) {
  REQUIRE(ours->ngeom == ref->ngeom);
  REQUIRE(ours->nmat == ref->nmat);
  REQUIRE(ours->ntex == ref->ntex);
  REQUIRE(ours->ntexdata == ref->ntexdata);
  REQUIRE(ours->nlight == ref->nlight);
  REQUIRE(ours->ncam == ref->ncam);
  const auto same_floats = [](const float* a, const float* b, long n) { return same_ints(a, b, n); };
  CHECK(same_floats(ours->geom_rgba, ref->geom_rgba, 4 * ours->ngeom));
  CHECK(same_ints(ours->geom_matid, ref->geom_matid, ours->ngeom));
  CHECK(same_floats(ours->mat_rgba, ref->mat_rgba, 4 * ours->nmat));
  CHECK(same_floats(ours->mat_reflectance, ref->mat_reflectance, ours->nmat));
  CHECK(same_floats(ours->mat_specular, ref->mat_specular, ours->nmat));
  CHECK(same_floats(ours->mat_shininess, ref->mat_shininess, ours->nmat));
  CHECK(same_floats(ours->mat_texrepeat, ref->mat_texrepeat, 2 * ours->nmat));
  CHECK(same_ints(ours->mat_texid, ref->mat_texid, ours->nmat));
  CHECK(same_ints(ours->tex_type, ref->tex_type, ours->ntex));
  CHECK(same_ints(ours->tex_width, ref->tex_width, ours->ntex));
  CHECK(same_ints(ours->tex_height, ref->tex_height, ours->ntex));
  CHECK(same_ints(ours->tex_rgb, ref->tex_rgb, ours->ntexdata));
  CHECK(max_diff(ours->light_pos, ref->light_pos, 3 * ours->nlight) == 0.0);
  CHECK(max_diff(ours->light_dir, ref->light_dir, 3 * ours->nlight) == 0.0);
  CHECK(same_floats(ours->light_diffuse, ref->light_diffuse, 3 * ours->nlight));
  CHECK(same_floats(ours->light_specular, ref->light_specular, 3 * ours->nlight));
  CHECK(same_floats(ours->light_cutoff, ref->light_cutoff, ours->nlight));
  CHECK(same_ints(ours->light_directional, ref->light_directional, ours->nlight));
  CHECK(max_diff(ours->cam_pos, ref->cam_pos, 3 * ours->ncam) == 0.0);
  CHECK(max_diff(ours->cam_quat, ref->cam_quat, 4 * ours->ncam) == 0.0);
  CHECK(same_ints(ours->cam_mode, ref->cam_mode, ours->ncam));
  CHECK(same_ints(ours->cam_bodyid, ref->cam_bodyid, ours->ncam));
  CHECK(std::memcmp(&ours->vis, &ref->vis, sizeof(mjVisual)) == 0);
  CHECK(ours->stat.extent == ref->stat.extent);
}

// 1000 steps of the ENV_SPEC action sequence from qpos0, resetting (noise-free) at episode ends
testing::Rollout long_rollout(envs::Env& env) {
  env.set_reset_noise(false);
  env.reset();
  testing::Rollout all;
  int t = 0;
  while (t < 1000) {
    const auto res = env.step(testing::spec_action(env.spec(), t));
    all.rewards.push_back(res.reward);
    all.obs.push_back(env.observation());
    ++t;
    if (res.terminated || res.truncated) env.reset();
  }
  return all;
}

}  // namespace

TEST_CASE("our MJCF models match Gymnasium's reference models", "[parity][envs]") {
  const fs::path ref = fs::path(reference_dir()) / "gymnasium-mujoco-assets";
  if (!fs::is_directory(ref)) CAERL_SKIP("reference models not found at " + ref.string());

  struct Case {
    const char* id;
    const char* file;
  };
  for (const Case& c :
       {Case{"Hopper-v4", "hopper.xml"}, Case{"Walker2d-v4", "walker2d.xml"}, Case{"Ant-v4", "ant.xml"},
        Case{"InvertedPendulum-v4", "inverted_pendulum.xml"}, Case{"Hopper-v4", "legacy-pre-v0.29/hopper.xml"},
        Case{"Walker2d-v4", "legacy-pre-v0.29/walker2d.xml"}}) {
    DYNAMIC_SECTION(c.id << " vs reference " << c.file) {
      const std::string ref_path = (ref / c.file).string();
      REQUIRE(fs::exists(ref_path));
      auto ours = envs::load_model(envs::find_asset(envs::env_spec(c.id).asset));
      auto theirs = envs::load_model(ref_path);
      compare_models(ours.get(), theirs.get());
      compare_visuals(ours.get(), theirs.get());

      auto env_ours = envs::make_env(c.id);
      auto env_ref = envs::make_env_from_model(c.id, ref_path);
      const auto a = long_rollout(*env_ours);
      const auto b = long_rollout(*env_ref);
      REQUIRE(a.rewards.size() == 1000);
      double dr = 0, dobs = 0;
      for (std::size_t t = 0; t < 1000; ++t) {
        dr = std::max(dr, std::abs(a.rewards[t] - b.rewards[t]));
        for (std::size_t i = 0; i < a.obs[t].size(); ++i) {
          dobs = std::max(dobs, std::abs(a.obs[t][i] - b.obs[t][i]));
        }
      }
      INFO("max |reward diff| " << dr << ", max |obs diff| " << dobs);
      CHECK(dr <= 1e-9);
      CHECK(dobs <= 1e-9);
    }
  }
}
