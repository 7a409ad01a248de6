#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hbm/anthropometry/body_size.hpp"
#include "hbm/body/human.hpp"
#include "hbm/body/model_data.hpp"
#include "hbm/body/shape_store.hpp"
#include "hbm/io/model_json.hpp"
#include "hbm/multibody/algorithms.hpp"
#include "hbm/sim/occupant.hpp"
#include "png_views.hpp"

namespace hbm::cli {

namespace {

const char* kHelp =
    "usage: hbm model [--preset 5F|50M|95M | --sex male|female --stature M --mass KG\n"
    "                  --sitting-height-ratio R] [--json] [--export FILE] [--png FILE]\n"
    "                  [--save FILE] [--modes N] [--write-shape-fits DIR]\n"
    "\n"
    "Builds the human body model of a body size (default: --preset 50M, the paper's 50th\n"
    "percentile male) and prints a summary.\n"
    "  --json           print the bodies, DoF, spine joints, total mass and skin as JSON\n"
    "  --export FILE    write the seated skin in the format of FILE's extension (.glb, .obj,\n"
    "                   .stl, .ply, ...)\n"
    "  --png FILE       draw side and front views of the skin with the joint centres marked\n"
    "  --save FILE      write the multibody model and its joint resistance as a readable\n"
    "                   JSON model file\n"
    "  --modes N        the stiffness audit: the model linearised at its seated start in the\n"
    "                   NBDL set-up (rigid seat fitted, floor, NBDL harness, body-part\n"
    "                   contact, hands on the thighs, posture maintenance spine_hips, settled,\n"
    "                   at rest), the N eigenmodes of\n"
    "                   largest |lambda| with the joint coordinate and the load group each\n"
    "                   belongs to, and the step an explicit integrator could take\n"
    "  --write-shape-fits DIR  fit the skin's shape to the body size afresh (and its sex's\n"
    "                   neck reference body) and write both fits to the store DIR\n"
    "                   (hbm/body/shape_store.hpp; the shipped store: human/data/shape_fits/,\n"
    "                   validation/tools/shape_fits.py)\n";

// The stiffness audit (--modes N): see kHelp.
void print_modes(const anthropometry::BodySize& size, int count) {
  sim::OccupantConfig cfg;
  cfg.body_size = size;
  cfg.environment.seat.enabled = true;
  cfg.environment.belts.system = sim::BeltSystem::NbdlHarness;
  cfg.environment.internal_contact = true;
  cfg.environment.seat.floor = true;  // as validation/cases/nbdl_15g_frontal.json
  cfg.environment.limbs.hands_on_thighs = true;
  cfg.posture_maintenance.enabled = true;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const auto model = std::make_shared<const sim::OccupantModel>(cfg);
  const auto t1 = Clock::now();
  sim::OccupantSimulation sim(model);
  const auto t2 = Clock::now();
  const auto& r = sim.settle_report();
  const sim::OccupantOutputs o = sim.outputs();
  std::printf(
      "seated start: model built in %.3f s, settled (%s, %ld steps, %ld evaluations, %ld "
      "Jacobians) in %.3f s\n",
      std::chrono::duration<double>(t1 - t0).count(),
      std::string(sim::settle_method_name(cfg.posture_maintenance.settle_method)).c_str(), r.steps,
      r.evaluations, r.jacobians, std::chrono::duration<double>(t2 - t1).count());
  std::printf(
      "  at t = 0 (m, J211 sled frame): H-point (%.5f, %.5f, %.5f), head CG (%.5f, %.5f, %.5f), "
      "T1 (%.5f, %.5f, %.5f)\n",
      o.pelvis_position.x(), o.pelvis_position.y(), o.pelvis_position.z(), o.head_cg_position.x(),
      o.head_cg_position.y(), o.head_cg_position.z(), o.t1_position.x(), o.t1_position.y(),
      o.t1_position.z());
  for (const bool undamped : {false, true}) {
    const std::vector<sim::LinearMode> modes = sim.modes(count, undamped);
    std::printf(
        "%sstiffness audit%s: the %d eigenmodes of largest |lambda| at the seated start (NBDL "
        "set-up, %d DoF, %d auxiliary states)\n",
        undamped ? "\n" : "",
        undamped ? ", undamped (the loads' velocity dependence left out)" : "",
        static_cast<int>(modes.size()), model->model().nv, model->thorax().aux_size());
    std::printf("%4s %12s %10s %8s  %-18s %-14s %6s  %-20s %6s\n", "#", "|lambda| 1/s", "f Hz",
                "zeta", "coordinate", "body", "share", "load group", "share");
    for (size_t i = 0; i < modes.size(); ++i) {
      const sim::LinearMode& md = modes[i];
      std::printf("%4zu %12.4g %10.4g %8.3f  %-18s %-14s %6.2f  %-20s %6.2f\n", i + 1, md.magnitude,
                  md.frequency, md.damping_ratio, md.coordinate.c_str(), md.body.c_str(),
                  md.coordinate_share, std::string(sim::load_group_name(md.group)).c_str(),
                  md.group_share);
    }
    if (!modes.empty())
      std::printf(
          "an explicit Runge-Kutta method (Dormand-Prince 5(4): stability interval about 3.3 "
          "along the negative real axis, about 3 along the imaginary) is stable for steps up "
          "to about %.3g s %s\n",
          3.0 / modes.front().magnitude,
          undamped ? "if the damping is treated implicitly" : "here");
  }
}

nlohmann::json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

int model_command(const std::vector<std::string>& args) {
  std::optional<std::string> preset, sex, export_path, png_path, save_path, fits_dir;
  std::optional<double> stature, mass, ratio;
  bool json = false;
  int modes = 0;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&] { return option_value(args, i); };
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (a == "--preset") {
      preset = value();
    } else if (a == "--sex") {
      sex = value();
    } else if (a == "--stature") {
      stature = number_option(a, value());
    } else if (a == "--mass") {
      mass = number_option(a, value());
    } else if (a == "--sitting-height-ratio") {
      ratio = number_option(a, value());
    } else if (a == "--json") {
      json = true;
    } else if (a == "--export") {
      export_path = value();
    } else if (a == "--png") {
      png_path = value();
    } else if (a == "--save") {
      save_path = value();
    } else if (a == "--write-shape-fits") {
      fits_dir = value();
    } else if (a == "--modes") {
      const double n = number_option(a, value());
      if (n < 1 || n > 1000 || n != std::floor(n))
        throw UsageError("--modes needs a whole number from 1 to 1000, got " + args[i]);
      modes = static_cast<int>(n);
    } else {
      throw UsageError("unknown option '" + a + "' (hbm model --help lists the options)");
    }
  }
  const bool custom = sex || stature || mass || ratio;
  if (preset && custom)
    throw UsageError(
        "--preset cannot be combined with --sex/--stature/--mass/--sitting-height-ratio");
  anthropometry::BodySize size;
  if (custom) {
    if (!sex || !stature || !mass || !ratio)
      throw UsageError(
          "a custom body size needs all of --sex, --stature, --mass and --sitting-height-ratio");
    size.sex = anthropometry::sex_from_string(*sex);
    size.stature = *stature;
    size.mass = *mass;
    size.sitting_height_ratio = *ratio;
  } else {
    size = anthropometry::preset(preset.value_or("50M"));
  }
  if (modes > 0) {
    print_modes(size, modes);
    return 0;
  }
  if (fits_dir) {
    body::ShapeFitOptions o;
    o.reuse = false;
    o.write = *fits_dir;
    const body::ModelData& md = *body::default_model_data();
    const body::HumanBody hb = body::build_human(size, md, o);  // its fits and volume integrals
    const body::ShapeFit& f = hb.shape;
    std::printf(
        "wrote the shape fits of %s (and its neck reference body) to %s: %s\n",
        anthropometry::to_json(size).dump().c_str(), fits_dir->c_str(),
        body::shape_fit_file_name(md, size, body::stored_neck_length_target(md, size)).c_str());
    (void)f;
    return 0;
  }

  const body::HumanBody h = body::build_human(size);
  const Model& m = h.model;
  Data d(m);
  forward_kinematics(m, d, m.neutral_configuration());

  if (export_path) skin::export_mesh(h.skin, *export_path);
  if (save_path) io::save_model(m, *save_path, h.resistance);
  if (png_path) {
    std::vector<Vec3> joints(d.p_base.begin(), d.p_base.end());
    write_views_png(h.skin, joints, *png_path);
  }

  int spine_joints = 0;
  for (const auto& name : body::spine_bodies())
    spine_joints += m.joint_type[static_cast<size_t>(m.body_index(name))] == JointType::Free;
  const bool closed = skin::is_closed_manifold(h.skin);
  if (json) {
    nlohmann::json j;
    j["body_size"] = anthropometry::to_json(size);
    nlohmann::json bodies = nlohmann::json::array();
    for (int i = 0; i < m.nbodies; ++i) {
      const auto k = static_cast<size_t>(i);
      const Inertia& I = m.inertia[k];
      bodies.push_back(
          {{"name", m.body_name[k]},
           {"parent", m.parent[k] < 0 ? "" : m.body_name[static_cast<size_t>(m.parent[k])]},
           {"joint", std::string(joint_type_name(m.joint_type[k]))},
           {"joint_name", m.joint_name[k]},
           {"mass", I.m},
           {"com", vec(point_position(d, i, I.com()))}});
    }
    j["frame"] =
        "model frame: x forward, y left, z up, m; origin at the H-point; reference posture";
    j["bodies"] = bodies;
    j["dof"] = m.nv;
    j["nq"] = m.nq;
    j["spine_joints"] = spine_joints;
    j["total_mass"] = m.total_mass();
    j["center_of_mass"] = vec(center_of_mass(m, d));
    j["density"] = h.density;  // kg/m^3, mean
    j["density_scale"] = h.density_scale;
    j["skin"] = {{"nodes", h.skin.n_nodes()},
                 {"triangles", h.skin.n_triangles()},
                 {"closed", closed},
                 {"area", skin::surface_area(h.skin)},
                 {"volume", skin::enclosed_volume(h.skin)}};
    nlohmann::json shape;
    shape["targets"] = h.shape.targets;
    nlohmann::json measures = nlohmann::json::array();
    for (const auto& sm : h.shape.measures)
      measures.push_back({{"name", sm.name},
                          {"target_of", sm.target_of},
                          {"target", sm.target},
                          {"achieved", sm.achieved}});
    shape["measures"] = measures;
    shape["scale"] = h.shape.scale;
    shape["rms_residual"] = h.shape.rms_residual;
    j["skin_shape"] = shape;
    nlohmann::json lm = nlohmann::json::object();
    for (int i = 0; i < static_cast<int>(m.landmarks.size()); ++i)
      lm[m.landmarks[static_cast<size_t>(i)].name] = vec(landmark_position(m, d, i));
    j["landmarks"] = lm;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("human body model: %s, stature %.3f m, mass %.1f kg, sitting height %.3f m\n",
                anthropometry::to_string(size.sex).data(), size.stature, size.mass,
                size.sitting_height());
    std::printf("  %d bodies, %d DoF, %d spine joints, total mass %.3f kg\n", m.nbodies, m.nv,
                spine_joints, m.total_mass());
    std::printf(
        "  skin: %d nodes, %d triangles, %s; shape fitted to the body, RMS residual "
        "%.2g\n",
        h.skin.n_nodes(), h.skin.n_triangles(), closed ? "closed" : "NOT closed",
        h.shape.rms_residual);
    for (const auto& sm : h.shape.measures)
      std::printf("    %-15s %-25s target %.4f  skin %.4f\n", sm.name.c_str(), sm.target_of.c_str(),
                  sm.target, sm.achieved);
  }
  return 0;
}

}  // namespace hbm::cli
