#include "hbm/fmu/variables.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "hbm/body/topology.hpp"

namespace hbm::fmu {

std::string_view to_string(Causality c) {
  switch (c) {
    case Causality::Parameter:
      return "parameter";
    case Causality::Input:
      return "input";
    case Causality::Output:
      return "output";
  }
  return "?";
}

std::string_view to_string(Variability v) {
  return v == Variability::Fixed ? "fixed" : "continuous";
}

std::string_view to_string(Initial i) {
  switch (i) {
    case Initial::None:
      return "";
    case Initial::Exact:
      return "exact";
    case Initial::Calculated:
      return "calculated";
  }
  return "?";
}

std::string_view to_string(Type t) {
  return t == Type::Real ? "Real" : "String";
}

Parameters default_parameters() {
  Parameters p;
  const sim::OccupantConfig c;  // the core's defaults
  p.body_preset = "50M";
  p.body_sex = std::string(anthropometry::to_string(c.body_size.sex));
  p.body_stature = c.body_size.stature;
  p.body_mass = c.body_size.mass;
  p.body_sitting_height_ratio = c.body_size.sitting_height_ratio;
  p.hpoint_x = c.h_point.x();
  p.hpoint_y = c.h_point.y();
  p.hpoint_z = c.h_point.z();
  p.gravity = c.gravity;
  p.integrator_rtol = c.integrator.rtol;
  p.integrator_atol = c.integrator.atol;
  p.integrator_max_step = c.integrator.max_step;
  p.integrator_method = std::string(sim::method_name(c.integrator.method));
  p.posture = sim::posture_text(c.posture);
  p.torso_angle = c.torso_angle;
  p.posture_maintenance = !c.posture_maintenance.enabled     ? "off"
                          : c.posture_maintenance.all_joints ? "all"
                                                             : "spine_hips";
  p.posture_maintenance_settle = c.posture_maintenance.settle_time;
  p.posture_maintenance_follow = c.posture_maintenance.follow_gravity ? "gravity" : "none";
  p.seated_start_reuse = "on";
  p.seated_start_store = "";
  p.animation_file = "";
  p.posture_maintenance_settle_method =
      std::string(sim::settle_method_name(c.posture_maintenance.settle_method));
  const sim::EnvironmentConfig& e = c.environment;
  p.seat = e.seat.enabled ? (e.seat.back ? "rigid" : "cushion") : "none";
  p.seat_placement = e.seat.fit ? "fit" : "given";
  p.seat_point_x = e.seat.point.x();
  p.seat_point_z = e.seat.point.z();
  p.seat_cushion_angle = e.seat.cushion_angle;
  p.seat_back_angle = e.seat.back_angle;
  p.floor = e.seat.floor ? "plane" : "none";
  p.limbs_hands = e.limbs.hands_on_thighs ? "on_thighs" : "free";
  for (const ResistanceScaleParameter& r : kResistanceScaleParameters) {
    p.*r.stiffness = c.resistance_scale.stiffness[static_cast<size_t>(r.region)];
    p.*r.damping = c.resistance_scale.damping[static_cast<size_t>(r.region)];
    p.*r.hysteresis = c.resistance_scale.hysteresis[static_cast<size_t>(r.region)];
  }
  p.limbs_feet = e.limbs.feet_held ? "held" : "free";
  p.floor_z = e.seat.floor_z;
  p.head_restraint = e.seat.head_restraint ? "plane" : "none";
  p.head_restraint_x = e.seat.head_restraint_x;
  p.head_restraint_gap = e.seat.head_restraint_gap;
  p.belts = std::string(sim::belt_system_name(e.belts.system));
  p.belts_slack = e.belts.slack;
  p.belts_pretension = e.belts.pretension;
  p.belts_friction = e.belts.friction;
  p.belts_slip = e.belts.slip ? "on" : "off";
  p.belts_snug = e.belts.snug ? "on" : "off";
  p.resistance_laws = c.in_vivo_laws ? "in_vivo" : "in_vitro";
  p.impactor = e.impactor.enabled ? "hub" : "none";
  p.impactor_mass = e.impactor.mass;
  p.impactor_velocity = e.impactor.velocity;
  p.impactor_height = e.impactor.height;
  p.impactor_gap = e.impactor.gap;
  p.contact_internal = e.internal_contact ? "on" : "off";
  return p;
}

const std::array<ResistanceScaleParameter, 6> kResistanceScaleParameters = {{
    {"lumbar_rotation", sim::ResistanceRegion::LumbarRotation,
     &Parameters::resistance_lumbar_rotation_stiffness,
     &Parameters::resistance_lumbar_rotation_damping,
     &Parameters::resistance_lumbar_rotation_hysteresis},
    {"lumbar_translation", sim::ResistanceRegion::LumbarTranslation,
     &Parameters::resistance_lumbar_translation_stiffness,
     &Parameters::resistance_lumbar_translation_damping,
     &Parameters::resistance_lumbar_translation_hysteresis},
    {"thoracic_rotation", sim::ResistanceRegion::ThoracicRotation,
     &Parameters::resistance_thoracic_rotation_stiffness,
     &Parameters::resistance_thoracic_rotation_damping,
     &Parameters::resistance_thoracic_rotation_hysteresis},
    {"thoracic_translation", sim::ResistanceRegion::ThoracicTranslation,
     &Parameters::resistance_thoracic_translation_stiffness,
     &Parameters::resistance_thoracic_translation_damping,
     &Parameters::resistance_thoracic_translation_hysteresis},
    {"cervical_rotation", sim::ResistanceRegion::CervicalRotation,
     &Parameters::resistance_cervical_rotation_stiffness,
     &Parameters::resistance_cervical_rotation_damping,
     &Parameters::resistance_cervical_rotation_hysteresis},
    {"cervical_translation", sim::ResistanceRegion::CervicalTranslation,
     &Parameters::resistance_cervical_translation_stiffness,
     &Parameters::resistance_cervical_translation_damping,
     &Parameters::resistance_cervical_translation_hysteresis},
}};

BaseUnit base_unit(std::string_view u) {
  if (u == "m") return {0, 1, 0, 0};
  if (u == "m/s") return {0, 1, -1, 0};
  if (u == "m/s2") return {0, 1, -2, 0};
  if (u == "rad") return {0, 0, 0, 1};
  if (u == "rad/s") return {0, 0, -1, 1};
  if (u == "rad/s2") return {0, 0, -2, 1};
  if (u == "N") return {1, 1, -2, 0};
  if (u == "N.m") return {1, 2, -2, 0};
  if (u == "N.s") return {1, 1, -1, 0};
  if (u == "kg") return {1, 0, 0, 0};
  if (u == "s") return {0, 0, 1, 0};
  if (u == "m2/s2") return {0, 2, -2, 0};
  if (u == "J") return {1, 2, -2, 0};
  if (u == "W") return {1, 2, -3, 0};
  throw std::invalid_argument("base_unit: no definition of the unit '" + std::string(u) + "'");
}

const Variable* Table::find(std::string_view name) const {
  for (const Variable& v : variables)
    if (v.name == name) return &v;
  return nullptr;
}

namespace {

// Shortest round-trip decimal text of a double.
std::string number(double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), r.ptr);
}

constexpr const char* kAxis[3] = {"x", "y", "z"};

// FNV-1a 64 over text, from a given offset basis.
std::uint64_t fnv1a(std::string_view text, std::uint64_t h) {
  for (const char ch : text) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ull;
  }
  return h;
}

// The GUID: two FNV-1a 64 hashes (standard offset basis, and that basis hashed with the text's
// length prefix) of a canonical text of every column of the table, formatted as a UUID.
std::string table_guid(const std::vector<Variable>& vars) {
  std::string text = "HumanBody FMU variable table v1\n";
  for (const Variable& v : vars) {
    text += v.name + '|' + std::to_string(v.vr) + '|' + std::string(to_string(v.causality)) + '|' +
            std::string(to_string(v.variability)) + '|' + std::string(to_string(v.initial)) + '|' +
            std::string(to_string(v.type)) + '|' + v.unit + '|' + v.start + '|' + v.description +
            '|' + std::to_string(static_cast<int>(v.dependency)) + '\n';
  }
  const std::uint64_t a = fnv1a(text, 14695981039346656037ull);
  const std::uint64_t b = fnv1a(text, fnv1a(std::to_string(text.size()), 0x84222325cbf29ce4ull));
  char buf[64];
  std::snprintf(buf, sizeof buf, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xffffu), static_cast<unsigned>(a & 0xffffu),
                static_cast<unsigned>(b >> 48),
                static_cast<unsigned long long>(b & 0xffffffffffffull));
  return buf;
}

class Builder {
 public:
  std::vector<Variable> vars;

  void real_parameter(std::string name, double Parameters::*member, std::string unit,
                      std::string core_field, std::string description) {
    Variable v =
        base(std::move(name), Causality::Parameter, std::move(unit), std::move(description));
    v.variability = Variability::Fixed;
    v.initial = Initial::Exact;
    v.real_parameter = member;
    v.start = number(defaults_.*member);
    v.core_field = std::move(core_field);
    vars.push_back(std::move(v));
  }

  void string_parameter(std::string name, std::string Parameters::*member, std::string core_field,
                        std::string description) {
    Variable v = base(std::move(name), Causality::Parameter, "", std::move(description));
    v.type = Type::String;
    v.variability = Variability::Fixed;
    v.initial = Initial::Exact;
    v.string_parameter = member;
    v.start = defaults_.*member;
    v.core_field = std::move(core_field);
    vars.push_back(std::move(v));
  }

  void input3(const std::string& prefix, int channel, const std::string& unit,
              const std::string& description) {
    for (int k = 0; k < 3; ++k) {
      Variable v = base(prefix + "." + kAxis[k], Causality::Input, unit,
                        description + ", " + kAxis[k] + " component");
      v.start.assign(1, '0');  // (not = "0": GCC 12's false -Wrestrict, its bug 105651)
      v.channel = channel;
      v.component = k;
      vars.push_back(std::move(v));
    }
  }

  void output(const std::string& name, int channel, int component, const std::string& unit,
              Dependency dep, OutputGetter get, const std::string& description) {
    Variable v = base(name, Causality::Output, unit, description);
    v.initial = Initial::Calculated;
    v.channel = channel;
    v.component = component;
    v.output = get;
    v.dependency = dep;
    vars.push_back(std::move(v));
  }

  // An output of OccupantOutputs::energy: the FMU computes it only when one is read.
  void energy_output(const std::string& name, int channel, int component, const std::string& unit,
                     Dependency dep, OutputGetter get, const std::string& description) {
    output(name, channel, component, unit, dep, get, description);
    vars.back().energy = true;
  }

  void injury_output(const std::string& name, const std::string& unit, InjuryGetter get,
                     const std::string& description) {
    Variable v = base(name, Causality::Output, unit, description);
    v.initial = Initial::Calculated;
    v.injury = get;
    v.dependency = Dependency::Rate;  // a function of the history (state) only; 0 at the start
    vars.push_back(std::move(v));
  }

  void output3(const std::string& prefix, int channel, const std::string& unit, Dependency dep,
               OutputGetter get, const std::string& description) {
    for (int k = 0; k < 3; ++k)
      output(prefix + "." + kAxis[k], channel, k, unit, dep, get,
             description + ", " + kAxis[k] + " component");
  }

 private:
  Parameters defaults_ = default_parameters();

  static Variable base(std::string name, Causality c, std::string unit, std::string description) {
    Variable v;
    v.name = std::move(name);
    v.causality = c;
    v.unit = std::move(unit);
    v.description = std::move(description);
    return v;
  }
};

using O = sim::OccupantOutputs;

Table build_table() {
  Builder b;
  // ---- Parameters ----
  b.string_parameter("body.preset", &Parameters::body_preset, "preset",
                     "Body size preset: 5F, 50M or 95M; empty for the custom size of body.sex, "
                     "body.stature, body.mass and body.sitting_height_ratio");
  b.string_parameter("body.sex", &Parameters::body_sex, "BodySize.sex",
                     "Sex of the custom body size (male or female); used when body.preset is "
                     "empty");
  b.real_parameter("body.stature", &Parameters::body_stature, "m", "BodySize.stature",
                   "Standing stature of the custom body size; used when body.preset is empty");
  b.real_parameter("body.mass", &Parameters::body_mass, "kg", "BodySize.mass",
                   "Total body mass of the custom body size; used when body.preset is empty");
  b.real_parameter("body.sitting_height_ratio", &Parameters::body_sitting_height_ratio, "",
                   "BodySize.sitting_height_ratio",
                   "Erect sitting height over stature of the custom body size (dimensionless); "
                   "used when body.preset is empty");
  b.real_parameter("hpoint.x", &Parameters::hpoint_x, "m", "OccupantConfig.h_point",
                   "H-point of the reference seated posture in the sled frame (SAE J211: x "
                   "forward), x component");
  b.real_parameter("hpoint.y", &Parameters::hpoint_y, "m", "OccupantConfig.h_point",
                   "H-point of the reference seated posture in the sled frame (SAE J211: y "
                   "right), y component");
  b.real_parameter("hpoint.z", &Parameters::hpoint_z, "m", "OccupantConfig.h_point",
                   "H-point of the reference seated posture in the sled frame (SAE J211: z "
                   "down), z component");
  b.real_parameter("gravity", &Parameters::gravity, "m/s2", "OccupantConfig.gravity",
                   "Magnitude of gravity, along the sled's down axis (+z J211); 0 to 100");
  b.real_parameter(
      "integrator.rtol", &Parameters::integrator_rtol, "", "OccupantConfig.integrator.rtol",
      "Relative tolerance of the integrator, in [1e-14, 0.1] (3e-4 for the default ros2; the "
      "reference solution is cvode_bdf at 1e-8); replaced by the tolerance of "
      "fmi2SetupExperiment when that is defined");
  b.real_parameter("integrator.atol", &Parameters::integrator_atol, "",
                   "OccupantConfig.integrator.atol",
                   "Absolute tolerance of the integrator, in [0, 0.1], in the state's units (m, "
                   "rad, m/s, rad/s)");
  b.real_parameter("integrator.max_step", &Parameters::integrator_max_step, "s",
                   "OccupantConfig.integrator.max_step",
                   "Largest internal step of the integrator, 0 (no limit) or in [1e-8, 1] s");
  b.string_parameter("integrator.method", &Parameters::integrator_method,
                     "OccupantConfig.integrator.method",
                     "Integrator: ros2 (linearly implicit Rosenbrock W-method of order 2, stable "
                     "across the body's stiff damping: the default), arkode_erk (adaptive "
                     "Dormand-Prince 5(4), the default before issue 23), cvode_adams, cvode_bdf "
                     "(the reference at integrator.rtol 1e-8), or rk4 (classical Runge-Kutta, "
                     "fixed step 1 us, inside its stability limit of 1.35 us for this body)");
  b.string_parameter("posture", &Parameters::posture, "OccupantConfig.posture",
                     "Initial posture offsets from the reference seated posture, by joint name: "
                     "'joint=rx,ry,rz' entries (rotation vector in the joint frame, rad: x "
                     "anterior, y left, z along the segment) separated by ';', e.g. "
                     "'C0C1=0,0.1,0; knee_l=0,0.3,0'; empty for none");
  b.real_parameter("torso_angle", &Parameters::torso_angle, "rad", "OccupantConfig.torso_angle",
                   "The whole body pitched about the H-point before seating, top rearward "
                   "positive (a recline), |angle| < 0.8 rad");
  b.string_parameter("posture_maintenance", &Parameters::posture_maintenance,
                     "OccupantConfig.posture_maintenance",
                     "Posture maintenance (muscle torques that hold the seated posture under "
                     "gravity, Hill-type, found by settling with the joints locked before t = "
                     "0): off (a cadaver), spine_hips (the 25 spine joints and both hips, as the "
                     "paper) or all (also the shoulder girdle and the limbs)");
  b.real_parameter("posture_maintenance.settle_time", &Parameters::posture_maintenance_settle, "s",
                   "OccupantConfig.posture_maintenance.settle_time",
                   "Duration of the settling before t = 0, (0, 10] s");
  b.string_parameter(
      "posture_maintenance.settle_method", &Parameters::posture_maintenance_settle_method,
      "OccupantConfig.posture_maintenance.settle_method",
      "How the settling is computed: implicit (dynamic relaxation by backward "
      "Euler in steps of at most 1 ms, about a second; the default) or explicit (the "
      "time integrator of integrator.method, the method before issue 23: a minute "
      "or more)");
  b.string_parameter("posture_maintenance.follow", &Parameters::posture_maintenance_follow,
                     "OccupantConfig.posture_maintenance.follow_gravity",
                     "What the actuators' held torques follow after the settling: gravity (the "
                     "default: the torque that holds each joint's load against gravity at the "
                     "current posture, less that at the settled one, is added to the settled "
                     "torque) or none (the settled torques, constant)");
  b.string_parameter("seated_start.reuse", &Parameters::seated_start_reuse,
                     "SeatedStartOptions.reuse",
                     "With posture maintenance, whether a seated start of the same body and "
                     "set-up is reused: on (the default: from this process's cache, from "
                     "seated_start.store, or from the starts shipped in resources/seated_starts "
                     "for the validation cases' set-ups; without work) or off (settled afresh)");
  b.string_parameter("seated_start.store", &Parameters::seated_start_store,
                     "SeatedStartOptions.read",
                     "A directory of seated starts (one file per body and set-up): looked in "
                     "before settling, and a start settled here is written to it; empty (the "
                     "default): none");
  // Environment.
  const std::string env = "OccupantConfig.environment.";
  b.string_parameter("seat", &Parameters::seat, env + "seat",
                     "Seat: none, rigid (two rigid planes, cushion and back: the NBDL seat) or "
                     "cushion (a flat horizontal surface without back support)");
  b.string_parameter("seat.placement", &Parameters::seat_placement, env + "seat.fit",
                     "fit: cushion, back, floor and head restraint moved to touch the body at t = "
                     "0; given: placed by seat.point, floor.z and head_restraint.x");
  b.real_parameter("seat.point.x", &Parameters::seat_point_x, "m", env + "seat.point",
                   "Where the cushion and back surfaces meet (mid-sagittal plane), SAE J211 sled "
                   "frame x; seat.placement given");
  b.real_parameter("seat.point.z", &Parameters::seat_point_z, "m", env + "seat.point",
                   "Where the cushion and back surfaces meet, SAE J211 sled frame z (down); "
                   "seat.placement given");
  b.real_parameter("seat.cushion.angle", &Parameters::seat_cushion_angle, "rad",
                   env + "seat.cushion_angle", "Cushion pitch, front edge up positive");
  b.real_parameter("seat.back.angle", &Parameters::seat_back_angle, "rad", env + "seat.back_angle",
                   "Seat back angle from vertical, top rearward positive");
  b.string_parameter("floor", &Parameters::floor, env + "seat.floor",
                     "Floor: none, or plane (horizontal, under the feet)");
  b.real_parameter("floor.z", &Parameters::floor_z, "m", env + "seat.floor_z",
                   "Floor height, SAE J211 sled frame z (down); seat.placement given");
  b.string_parameter("resistance.laws", &Parameters::resistance_laws, "OccupantConfig.in_vivo_laws",
                     "in_vivo: the spine's joint laws with the lumped in-vivo factors identified "
                     "on the NBDL volunteers (resources/joint_resistance/in_vivo.json: muscles "
                     "included, as the paper's laws); in_vitro: the cadaver segments' laws alone");
  for (const ResistanceScaleParameter& r : kResistanceScaleParameters) {
    std::string region(r.id);
    std::replace(region.begin(), region.end(), '_', ' ');
    b.real_parameter(std::string("resistance.") + r.id + ".stiffness_scale", r.stiffness, "",
                     "OccupantConfig.resistance_scale.stiffness",
                     "Factor on the loads (loading curves and stops) of the " + region +
                         " joint laws, (0, 100]; 1 = as shipped (sensitivity and identification)");
    b.real_parameter(
        std::string("resistance.") + r.id + ".damping_scale", r.damping, "",
        "OccupantConfig.resistance_scale.damping",
        "Factor on the damping of the " + region + " joint laws, (0, 100]; 1 = as shipped");
    b.real_parameter(std::string("resistance.") + r.id + ".hysteresis", r.hysteresis, "",
                     "OccupantConfig.resistance_scale.hysteresis",
                     "Hysteresis energy fraction eta of the " + region +
                         " joint laws (both sides, stops included), [0, 0.95]; -1 = the laws' "
                         "own (0.3 as shipped)");
  }
  b.string_parameter("limbs.hands", &Parameters::limbs_hands, env + "limbs.hands_on_thighs",
                     "Hands: free, or on_thighs (each hand held at its place over its thigh by a "
                     "spring-damper, 5 kN/m, 200 N s/m per axis: a set-up's assumption)");
  b.string_parameter("limbs.feet", &Parameters::limbs_feet, env + "limbs.feet_held",
                     "Feet: free, or held (each foot held at its place relative to the sled by a "
                     "spring-damper, 5 kN/m, 200 N s/m per axis: a footrest's assumption)");
  b.string_parameter("head_restraint", &Parameters::head_restraint, env + "seat.head_restraint",
                     "Head restraint: none, or plane (vertical, behind the head; rear loading)");
  b.real_parameter("head_restraint.x", &Parameters::head_restraint_x, "m",
                   env + "seat.head_restraint_x",
                   "Head restraint surface, SAE J211 sled frame x; seat.placement given");
  b.real_parameter("head_restraint.gap", &Parameters::head_restraint_gap, "m",
                   env + "seat.head_restraint_gap",
                   "Gap between the back of the head and the head restraint; seat.placement fit");
  b.string_parameter("belts", &Parameters::belts, env + "belts.system",
                     "Belts: none, nbdl_harness (two shoulder straps, lap belt, inverted-V pelvic "
                     "strap) or three_point (D-ring over the left shoulder)");
  b.real_parameter("belts.slack", &Parameters::belts_slack, "m", env + "belts.slack",
                   "Slack of each belt at t = 0");
  b.real_parameter("belts.pretension", &Parameters::belts_pretension, "N", env + "belts.pretension",
                   "Tension of each belt at t = 0 (without slack)");
  b.real_parameter("belts.friction", &Parameters::belts_friction, "", env + "belts.friction",
                   "Friction coefficient where a belt may slip through a routing point");
  b.string_parameter("belts.slip", &Parameters::belts_slip, env + "belts.slip",
                     "on: the belts slide through their routing points on the body (capstan "
                     "friction belts.friction); off: every segment keeps its own material");
  b.string_parameter("belts.snug", &Parameters::belts_snug, env + "belts.snug",
                     "on: after the seated start's settling (posture maintenance), each belt "
                     "segment left slacker than belts.slack and belts.pretension give at the "
                     "settled body is taken in to that (a harness tightened once the occupant "
                     "sits); off: the belts keep the lengths fitted to the reference posture");
  b.string_parameter("impactor", &Parameters::impactor, env + "impactor",
                     "Thorax impactor: none, or hub (rigid 152.4 mm face, 12.7 mm edge radius, "
                     "guided along the sled's x axis at the mid-sternum)");
  b.real_parameter("impactor.mass", &Parameters::impactor_mass, "kg", env + "impactor.mass",
                   "Impactor mass");
  b.real_parameter("impactor.velocity", &Parameters::impactor_velocity, "m/s",
                   env + "impactor.velocity", "Impactor speed towards the body at t = 0");
  b.real_parameter("impactor.height", &Parameters::impactor_height, "m", env + "impactor.height",
                   "Impactor centreline above the mid-sternum");
  b.real_parameter("impactor.gap", &Parameters::impactor_gap, "m", env + "impactor.gap",
                   "Gap between the impactor face and the skin at t = 0");
  b.string_parameter("contact.internal", &Parameters::contact_internal, env + "internal_contact",
                     "Contact between body parts (chin-chest, arms-torso, thighs-abdomen, "
                     "hands-thighs): on or off");
  // Output files.
  b.string_parameter(
      "animation.file", &Parameters::animation_file,
      "sim::AnimationRecorder (hbm/sim/animation.hpp)",
      "A glTF 2.0 binary file (.glb) the run's animation is written to: the skin deforming with "
      "the bodies, the belts, the seat and the impactor, one frame per communication point, in "
      "the sled's frame (glTF +Z = sled x forward, +Y up, +X the occupant's left; origin the "
      "J211 sled origin; m). Written at fmi2ExitInitializationMode (a path that cannot be "
      "written is refused there), rewritten as the run goes (always a complete file of the "
      "frames so far) and at a failed step, finished at fmi2Terminate. Empty (the default): "
      "none");

  // ---- Inputs ----
  b.input3("sled.acc", -1, "m/s2",
           "Sled acceleration (inertial), SAE J211 sled frame (x forward, y right, z down)");
  for (int p = 0; p < sim::kPortCount; ++p) {
    const std::string n(sim::port_name(p));
    b.input3("port." + n + ".force", p, "N",
             "External force on the body at the port " + n + ", SAE J211 sled frame");
  }

  // ---- Outputs ----
  for (int p = 0; p < sim::kPortCount; ++p) {
    const std::string n(sim::port_name(p));
    b.output3(
        "port." + n + ".pos", p, "m", Dependency::Position,
        [](const O& o, int ch, int k) { return o.ports[static_cast<size_t>(ch)].position[k]; },
        "Position of the port " + n + " relative to the sled origin, SAE J211 sled frame");
    b.output3(
        "port." + n + ".vel", p, "m/s", Dependency::Rate,
        [](const O& o, int ch, int k) { return o.ports[static_cast<size_t>(ch)].velocity[k]; },
        "Velocity of the port " + n + " relative to the sled, SAE J211 sled frame");
  }
  b.output3(
      "head.cg.pos", -1, "m", Dependency::Position,
      [](const O& o, int, int k) { return o.head_cg_position[k]; },
      "Head centre of gravity relative to the sled origin, SAE J211 sled frame");
  b.output3(
      "t1.pos", -1, "m", Dependency::Position,
      [](const O& o, int, int k) { return o.t1_position[k]; },
      "T1 vertebral body centre relative to the sled origin, SAE J211 sled frame");
  b.output3(
      "t8.pos", -1, "m", Dependency::Position,
      [](const O& o, int, int k) { return o.t8_position[k]; },
      "T8 vertebral body centre relative to the sled origin, SAE J211 sled frame (the spine "
      "reference of the thorax impact corridors)");
  b.output3(
      "pelvis.pos", -1, "m", Dependency::Position,
      [](const O& o, int, int k) { return o.pelvis_position[k]; },
      "Pelvis point (H-point, the hip joint centres' midpoint) relative to the sled origin, SAE "
      "J211 sled frame");
  b.output(
      "head.angle.y", -1, 0, "rad", Dependency::Rate,
      [](const O& o, int, int) { return o.head_angle_y; },
      "Head rotation relative to the sled about the lateral axis, flexion (chin to chest) "
      "positive");
  b.output(
      "t1.angle.y", -1, 0, "rad", Dependency::Rate,
      [](const O& o, int, int) { return o.t1_angle_y; },
      "T1 rotation relative to the sled about the lateral axis, flexion positive");
  b.output3(
      "head.cg.acc", -1, "m/s2", Dependency::Load,
      [](const O& o, int, int k) { return o.head_cg_acceleration[k]; },
      "Head CG acceleration as an accelerometer reads it (specific force), head local J211 "
      "frame");
  b.output3(
      "t1.acc", -1, "m/s2", Dependency::Load,
      [](const O& o, int, int k) { return o.t1_acceleration[k]; },
      "T1 acceleration as an accelerometer reads it (specific force), T1 local J211 frame");
  b.output3(
      "pelvis.acc", -1, "m/s2", Dependency::Load,
      [](const O& o, int, int k) { return o.pelvis_acceleration[k]; },
      "Pelvis acceleration as an accelerometer reads it (specific force), pelvis local J211 "
      "frame");
  b.output3(
      "head.angvel", -1, "rad/s", Dependency::Rate,
      [](const O& o, int, int k) { return o.head_angular_velocity[k]; },
      "Head angular velocity (inertial), head local J211 frame");
  b.output3(
      "head.angacc", -1, "rad/s2", Dependency::Load,
      [](const O& o, int, int k) { return o.head_angular_acceleration[k]; },
      "Head angular acceleration (inertial), head local J211 frame");
  b.output3(
      "neck.upper.force", -1, "N", Dependency::Load,
      [](const O& o, int, int k) { return o.upper_neck.force[k]; },
      "Upper neck (occipital condyles, C0C1) force on the head, head local J211 frame, Fz "
      "positive in tension");
  b.output3(
      "neck.upper.moment", -1, "N.m", Dependency::Load,
      [](const O& o, int, int k) { return o.upper_neck.moment[k]; },
      "Upper neck (C0C1) moment on the head about the condyles, head local J211 frame, My "
      "positive in flexion");
  b.output3(
      "neck.lower.force", -1, "N", Dependency::Load,
      [](const O& o, int, int k) { return o.lower_neck.force[k]; },
      "Lower neck (C7T1) force on C7, C7 local J211 frame, Fz positive in tension");
  b.output3(
      "neck.lower.moment", -1, "N.m", Dependency::Load,
      [](const O& o, int, int k) { return o.lower_neck.moment[k]; },
      "Lower neck (C7T1) moment on C7 about the joint centre, C7 local J211 frame, My positive "
      "in flexion");
  b.output3(
      "lumbar.force", -1, "N", Dependency::Load,
      [](const O& o, int, int k) { return o.lumbar.force[k]; },
      "Lumbar (L5S1) force on L5, L5 local J211 frame, Fz positive in tension");
  b.output3(
      "lumbar.moment", -1, "N.m", Dependency::Load,
      [](const O& o, int, int k) { return o.lumbar.moment[k]; },
      "Lumbar (L5S1) moment on L5 about the joint centre, L5 local J211 frame, My positive in "
      "flexion");

  b.output3(
      "femur.left.force", -1, "N", Dependency::Load,
      [](const O& o, int, int k) { return o.femur_left.force[k]; },
      "Left femur section force at the knee joint centre (distal femur), on the thigh from the "
      "shank; femur frame: z along the femur from hip to knee, y right, x = y cross z; Fz "
      "negative in compression (J211)");
  b.output3(
      "femur.left.moment", -1, "N.m", Dependency::Load,
      [](const O& o, int, int k) { return o.femur_left.moment[k]; },
      "Left femur section moment at the knee joint centre, on the thigh from the shank, about the "
      "knee joint centre, femur frame (as femur.left.force)");
  b.output3(
      "femur.right.force", -1, "N", Dependency::Load,
      [](const O& o, int, int k) { return o.femur_right.force[k]; },
      "Right femur section force at the knee joint centre (distal femur), on the thigh from the "
      "shank; femur frame: z along the femur from hip to knee, y right, x = y cross z; Fz "
      "negative in compression (J211)");
  b.output3(
      "femur.right.moment", -1, "N.m", Dependency::Load,
      [](const O& o, int, int k) { return o.femur_right.moment[k]; },
      "Right femur section moment at the knee joint centre, on the thigh from the shank, about "
      "the knee joint centre, femur frame (as femur.right.force)");

  // ---- Environment outputs ----
  for (size_t i = 0; i < sim::kBeltNames.size(); ++i) {
    const std::string n(sim::kBeltNames[i]);
    b.output(
        "belt." + n + ".force", static_cast<int>(i), 0, "N", Dependency::Contact,
        [](const O& o, int ch, int) { return o.environment.belt[static_cast<size_t>(ch)]; },
        "Tension of the belt " + n +
            " in its segment at its first point, the anchor (0 if "
            "the belt system has none)");
    b.output(
        "belt." + n + ".force_max", static_cast<int>(i), 0, "N", Dependency::Contact,
        [](const O& o, int ch, int) { return o.environment.belt_max[static_cast<size_t>(ch)]; },
        "Largest segment tension along the belt " + n +
            " (the segments differ by the friction at the routing points; 0 if the belt "
            "system has none)");
  }
  for (const char* part : {"cushion", "back"})
    for (int k : {0, 2}) {
      const bool cushion = part[0] == 'c';
      b.output(
          std::string("seat.") + part + ".force." + kAxis[k], cushion ? 0 : 1, k, "N",
          Dependency::Contact,
          [](const O& o, int ch, int kk) {
            return (ch == 0 ? o.environment.cushion : o.environment.back)[kk];
          },
          std::string("Resultant force of the seat ") + part +
              " on the body, SAE J211 sled frame, " + kAxis[k] + " component");
    }
  for (int k : {0, 2})
    b.output(
        std::string("head_restraint.force.") + kAxis[k], -1, k, "N", Dependency::Contact,
        [](const O& o, int, int kk) { return o.environment.head_restraint[kk]; },
        std::string("Resultant force of the head restraint on the head, SAE J211 sled frame, ") +
            kAxis[k] + " component (0 without a head restraint or before contact)");
  b.output(
      "contact.max_penetration", -1, 0, "m", Dependency::Contact,
      [](const O& o, int, int) { return o.environment.max_penetration; },
      "Deepest penetration of a skin node into the seat, floor, head restraint or impactor");
  b.output(
      "impactor.force", -1, 0, "N", Dependency::Load,
      [](const O& o, int, int) { return o.impactor_force; },
      "Impactor force on the body, positive pressing (mass times deceleration, as measured)");
  b.output(
      "impactor.pos", -1, 0, "m", Dependency::Rate,
      [](const O& o, int, int) { return o.impactor_position; },
      "Impactor face travel from its start, along its axis towards the body");
  b.output(
      "chest.deflection", -1, 0, "m", Dependency::Rate,
      [](const O& o, int, int) { return o.chest_deflection; },
      "Chest deflection, compression positive: the mid-sternum's displacement relative to the "
      "spine at T10 along the thorax's antero-posterior axis (fixed in T10)");
  static constexpr const char* kChestPoints[4] = {"upper_left", "upper_right", "lower_left",
                                                  "lower_right"};
  for (int i = 0; i < 4; ++i)
    b.output(
        std::string("chest.deflection.") + kChestPoints[i], i, 0, "m", Dependency::Rate,
        [](const O& o, int c, int) { return o.chest_deflection_4[static_cast<size_t>(c)]; },
        std::string("Chest deflection at the ") + kChestPoints[i] +
            " THOR-50M sensor position, relative to the spine at T10, compression positive");
  b.output(
      "chest.deflection_rate", -1, 0, "m/s", Dependency::Rate,
      [](const O& o, int, int) { return o.chest_deflection_rate; },
      "Rate of the mid-sternum chest deflection (compression positive)");
  b.output(
      "chest.vc", -1, 0, "m/s", Dependency::Rate, [](const O& o, int, int) { return o.chest_vc; },
      "Viscous criterion, instantaneous: 1.3 x deflection rate x deflection / 0.229 m");

  // ---- Spine joints (OccupantOutputs::spine): diagnostics ----
  for (size_t i = 0; i < body::spine_joints().size(); ++i) {
    const std::string j = body::spine_joints()[i];
    const int ch = static_cast<int>(i);
    b.output(
        "spine." + j + ".flexion", ch, 0, "rad", Dependency::Position,
        [](const O& o, int c, int) { return o.spine[static_cast<size_t>(c)].rotation.y(); },
        "Spine joint " + j +
            ": flexion of the upper vertebra relative to the lower (rotation vector's y "
            "component in the joint frame x anterior, y left, z up; extension negative)");
    b.output(
        "spine." + j + ".shear", ch, 0, "m", Dependency::Position,
        [](const O& o, int c, int) { return o.spine[static_cast<size_t>(c)].translation.x(); },
        "Spine joint " + j +
            ": anterior shear of the upper vertebra relative to the lower "
            "(joint frame x)");
    b.output(
        "spine." + j + ".distraction", ch, 0, "m", Dependency::Position,
        [](const O& o, int c, int) { return o.spine[static_cast<size_t>(c)].translation.z(); },
        "Spine joint " + j +
            ": axial distraction of the upper vertebra from the lower (joint "
            "frame z; compression negative)");
  }

  // ---- Energy flows (hbm/sim/occupant.hpp, OccupantEnergy): diagnostics ----
  b.energy_output(
      "energy.kinetic", -1, 0, "J", Dependency::Rate,
      [](const O& o, int, int) { return o.energy.kinetic; },
      "Kinetic energy of the body relative to the sled");
  for (int r = 0; r < sim::kBodyRegionCount - 1; ++r) {  // not "other" (the impactor)
    const std::string name(sim::body_region_name(static_cast<sim::BodyRegion>(r)));
    b.energy_output(
        "energy.kinetic." + name, r, 0, "J", Dependency::Rate,
        [](const O& o, int ch, int) { return o.energy.kinetic_region[static_cast<size_t>(ch)]; },
        "Kinetic energy of the " + name + " relative to the sled (part of energy.kinetic)");
  }
  constexpr const char* kGroupIds[sim::kLoadGroupCount] = {
      "gravity", "joint_resistance", "thorax", "posture", "restraints", "ports", "seat",
      "belts",   "body_contact"};
  for (int g = 0; g < sim::kLoadGroupCount; ++g)
    b.energy_output(
        std::string("energy.power.") + kGroupIds[g], g, 0, "W", Dependency::Load,
        [](const O& o, int ch, int) { return o.energy.power[static_cast<size_t>(ch)]; },
        "Power of the load group '" +
            std::string(sim::load_group_name(static_cast<sim::LoadGroup>(g))) +
            "' on the body relative to the sled (generalized force . velocity; negative: the "
            "group takes energy from the motion); the powers sum to the rate of the kinetic "
            "energy. Gravity includes the sled's inertial load");
  for (int r = 0; r < sim::kResistanceRegionCount; ++r) {
    std::string id(sim::resistance_region_name(static_cast<sim::ResistanceRegion>(r)));
    std::replace(id.begin(), id.end(), ' ', '_');
    b.energy_output(
        "energy.power.resistance." + id, r, 0, "W", Dependency::Rate,
        [](const O& o, int ch, int) { return o.energy.resistance_power[static_cast<size_t>(ch)]; },
        "Power of the joint resistance of the region '" +
            std::string(sim::resistance_region_name(static_cast<sim::ResistanceRegion>(r))) +
            "' (sum of its coordinates' generalized force x rate; part of "
            "energy.power.joint_resistance)");
  }

  // ---- Momentum balance by region (OccupantOutputs::momentum, OccupantEnergy::force): the
  // impulse diagnostics, in the sagittal plane (J211 sled frame x forward, z down) ----
  // The load groups with external wrenches (joint resistance and posture act only through the
  // joints: OccupantEnergy::force).
  constexpr std::array<int, 7> kForceGroups = {
      static_cast<int>(sim::LoadGroup::Gravity),    static_cast<int>(sim::LoadGroup::Thorax),
      static_cast<int>(sim::LoadGroup::Restraints), static_cast<int>(sim::LoadGroup::Ports),
      static_cast<int>(sim::LoadGroup::Seat),       static_cast<int>(sim::LoadGroup::Belts),
      static_cast<int>(sim::LoadGroup::BodyContact)};
  constexpr int kRegions = sim::kBodyRegionCount;
  for (int r = 0; r < kRegions - 1; ++r) {  // not "other" (the impactor)
    const std::string name(sim::body_region_name(static_cast<sim::BodyRegion>(r)));
    for (const int comp : {0, 2}) {
      const std::string axis = comp == 0 ? "x" : "z";
      b.output(
          "momentum." + name + "." + axis, r, comp, "N.s", Dependency::Rate,
          [](const O& o, int ch, int c) { return o.momentum[static_cast<size_t>(ch)][c]; },
          "Linear momentum of the " + name + " relative to the sled, J211 sled " + axis +
              " (sum of its bodies' mass x centre of mass velocity)");
      for (const int g : kForceGroups) {
        b.energy_output(
            std::string("force.") + kGroupIds[g] + "." + name + "." + axis, g * kRegions + r, comp,
            "N",
            g == static_cast<int>(sim::LoadGroup::Gravity) ? Dependency::Load : Dependency::Contact,
            [](const O& o, int ch, int c) {
              return o.energy
                  .force[static_cast<size_t>(ch / kRegions)][static_cast<size_t>(ch % kRegions)][c];
            },
            "Net force of the load group '" +
                std::string(sim::load_group_name(static_cast<sim::LoadGroup>(g))) + "' on the " +
                name + ", J211 sled " + axis +
                " (its external loads on the region's bodies; gravity includes the sled's "
                "inertial load). With force.joints." +
                name + "." + axis + " the forces sum to the rate of momentum." + name + "." + axis);
      }
      b.energy_output(
          "force.joints." + name + "." + axis, r, comp, "N", Dependency::Load,
          [](const O& o, int ch, int c) {
            double f = o.momentum_rate[static_cast<size_t>(ch)][c];
            for (const auto& group : o.energy.force) f -= group[static_cast<size_t>(ch)][c];
            return f;
          },
          "Net force the joints on the boundary of the " + name + " transmit to it, J211 sled " +
              axis +
              " (the rate of its momentum less the load groups' forces on it: the constraint "
              "forces and the joint-space loads, joint resistance and posture, of the joints "
              "that connect it to the other regions)");
    }
  }

  // ---- Running injury criteria (hbm/injury/running.hpp) ----
  // Updated at every communication point from the outputs there, filtered causally (one forward
  // pass of the class's J211 filter at the communication step; a class too high for the step is
  // not applied). Differences from post-processing (hbm criteria) on the NBDL case: README.md,
  // "Injury criteria as FMU outputs".
  const std::string causal =
      " Running maximum up to the current communication point, channels filtered causally "
      "(forward pass only, at the communication step; a class the step is too coarse for, "
      "h >= 1/(4.155 CFC), is not applied)";
  b.injury_output(
      "injury.hic15", "", [](const injury::RunningValues& r) { return r.hic15; },
      "HIC15 (head CG resultant in g, CFC 1000, windows up to 15 ms)." + causal +
          "; NBDL 15 g: equal to hbm criteria at 1 ms (both unfiltered), -0.004 % at 0.2 ms");
  b.injury_output(
      "injury.hic36", "", [](const injury::RunningValues& r) { return r.hic36; },
      "HIC36 (windows up to 36 ms)." + causal +
          "; NBDL 15 g: equal to hbm criteria at 1 ms, -0.0003 % at 0.2 ms");
  b.injury_output(
      "injury.head_a3ms", "", [](const injury::RunningValues& r) { return r.head_a3ms_g; },
      "Head 3 ms acceleration in g (the resultant exceeded for a cumulative 3 ms; 0 before 3 ms "
      "have passed)." +
          causal);
  b.injury_output(
      "injury.nij", "", [](const injury::RunningValues& r) { return r.nij; },
      "Nij, upper neck Fz and My at CFC 600, 50th male intercepts, largest of the four modes." +
          causal);
  b.injury_output(
      "injury.chest_deflection_max", "m",
      [](const injury::RunningValues& r) { return r.chest_deflection_max; },
      "Largest mid-sternum chest deflection (compression positive), CFC 180." + causal +
          "; the forward pass lags about 0.6 ms; NBDL 15 g: +0.004 % (1 ms), -0.004 % (0.2 ms) "
          "from hbm "
          "criteria");
  b.injury_output(
      "injury.vc_max", "m/s", [](const injury::RunningValues& r) { return r.vc_max; },
      "Largest viscous criterion 1.3 V D / 0.229 m, D CFC 180, V by the 4-point difference; two "
      "communication steps behind the current point." +
          causal + "; NBDL 15 g: +0.026 % (1 ms), -1.1 % (0.2 ms) from hbm criteria");
  b.injury_output(
      "injury.nic", "m2/s2", [](const injury::RunningValues& r) { return r.nic; },
      "Neck injury criterion 0.2 a_rel + v_rel^2 (T1 minus head x acceleration, CFC 180), "
      "largest within the first 150 ms." +
          causal + "; NBDL 15 g: -0.38 % (1 ms), +0.08 % (0.2 ms) from hbm criteria");

  Table t;
  t.variables = std::move(b.vars);
  std::set<std::string> units, names;
  for (size_t i = 0; i < t.variables.size(); ++i) {
    Variable& v = t.variables[i];
    if (!names.insert(v.name).second)
      throw std::logic_error("HumanBody variable table: duplicate name " + v.name);
    std::vector<int>& index = v.type == Type::Real ? t.real : t.string;
    v.vr = static_cast<fmi2ValueReference>(index.size());
    index.push_back(static_cast<int>(i));
    if (!v.unit.empty()) {
      (void)base_unit(v.unit);  // every unit has a definition
      units.insert(v.unit);
    }
  }
  t.units.assign(units.begin(), units.end());
  t.guid = table_guid(t.variables);
  return t;
}

}  // namespace

const Table& table() {
  static const Table t = build_table();
  return t;
}

}  // namespace hbm::fmu
