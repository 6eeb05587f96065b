// The scenario's `faults:` list (docs/cosim.md "Faults"): rotor failures, measurement noise and
// bias, radio delay, loss and range. Each entry is validated here once; an error names the file,
// the entry's field and the value ("faults[2].probability: must be in [0, 1], got 1.5").
#include <algorithm>
#include <string>
#include <vector>

#include "controller/errors.h"
#include "cosim/scenario.h"
#include "cosim/scenario_loader.h"
#include "cosim/yaml_reader.h"
#include "sim/quadrotor.h"

namespace skein::cosim {

const char* to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::rotor:
      return "rotor";
    case FaultKind::measurement_noise:
      return "measurement_noise";
    case FaultKind::measurement_bias:
      return "measurement_bias";
    case FaultKind::radio_delay:
      return "radio_delay";
    case FaultKind::radio_loss:
      return "radio_loss";
    case FaultKind::radio_range:
      return "radio_range";
    case FaultKind::clock_offset:
      return "clock_offset";
  }
  return "unknown";
}

bool is_radio(FaultKind kind) {
  return kind == FaultKind::radio_delay || kind == FaultKind::radio_loss ||
         kind == FaultKind::radio_range || kind == FaultKind::clock_offset;
}

bool FaultConfig::applies_to(int vehicle) const {
  return vehicles.empty() || std::find(vehicles.begin(), vehicles.end(), vehicle) != vehicles.end();
}

bool FaultConfig::applies_to_link(int sender, int receiver) const {
  return applies_to(sender) && (receivers.empty() || std::find(receivers.begin(), receivers.end(),
                                                               receiver) != receivers.end());
}

namespace detail {

// A vehicle name, a list of names, or `all` (the same as leaving the key out): indices, sorted.
std::vector<int> Loader::read_vehicle_set(Reader& r, const std::string& key) const {
  std::vector<int> out;
  if (!r.has(key)) return out;
  Reader v = r.child(key);
  if (v.is_scalar() && v.node().Scalar() == "all") return out;
  const std::vector<std::string> names = v.as_strings();
  if (names.empty()) v.fail("must name at least one vehicle (or be `all`)");
  for (std::size_t k = 0; k < names.size(); ++k) {
    const int i = vehicle_or_fail(v.is_sequence() ? v.at(k) : v, names[k]);
    if (std::find(out.begin(), out.end(), i) != out.end())
      (v.is_sequence() ? v.at(k) : v).fail("vehicle listed twice");
    out.push_back(i);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// a bound or a bias per axis: one number for every axis, or one per axis (dims)
Eigen::Vector3d read_axes(Reader& r, const std::string& key, int dims, bool non_negative) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  if (!r.has(key)) return out;
  Reader v = r.child(key);
  if (v.is_scalar()) {
    out.head(dims).setConstant(v.as_double());
  } else {
    out.head(dims) = v.as_vector(static_cast<std::size_t>(dims));
  }
  if (non_negative && (out.array() < 0.0).any()) v.fail("must be >= 0");
  return out;
}

}  // namespace

void Loader::read_faults(Reader& root) {
  if (!root.has("faults")) return;
  Reader list = root.child("faults");
  if (list.is_null()) return;
  list.require_sequence();
  for (std::size_t k = 0; k < list.size(); ++k) {
    Reader r = list.at(k);
    r.require_map();
    FaultConfig f;
    f.field = r.path();
    const std::string kind =
        r.child("kind").as_choice({"rotor", "measurement_noise", "measurement_bias", "radio_delay",
                                   "radio_loss", "radio_range", "clock_offset"});
    f.kind = kind == "rotor"               ? FaultKind::rotor
             : kind == "measurement_noise" ? FaultKind::measurement_noise
             : kind == "measurement_bias"  ? FaultKind::measurement_bias
             : kind == "radio_delay"       ? FaultKind::radio_delay
             : kind == "radio_loss"        ? FaultKind::radio_loss
             : kind == "radio_range"       ? FaultKind::radio_range
                                           : FaultKind::clock_offset;
    // times: a rotor fails `at_s`; the others act on [start_s, end_s)
    const std::string start_key = f.kind == FaultKind::rotor ? "at_s" : "start_s";
    if (f.kind == FaultKind::rotor) {
      Reader a = r.child("at_s");
      f.start_tick = tick_of(a, a.as_double());
    } else if (r.has("start_s")) {
      Reader a = r.child("start_s");
      f.start_tick = tick_of(a, a.as_double());
    }
    if (r.has("end_s")) {
      Reader e = r.child("end_s");
      f.end_tick = tick_of(e, e.as_double());
      if (f.end_tick <= f.start_tick) e.fail("must be after " + start_key);
    }
    // the radio and the clocks it dates plans by exist only where plans are broadcast
    if (is_radio(f.kind) && (sc.controller.scheme == controller::Scheme::centralized ||
                             sc.controller.scheme == controller::Scheme::direct))
      r.child("kind").fail(std::string("has no effect with controller.scheme ") +
                           controller::to_string(sc.controller.scheme) +
                           " (no plans are broadcast)");
    switch (f.kind) {
      case FaultKind::rotor: {
        Reader v = r.child("vehicle");
        f.vehicles = {vehicle_or_fail(v, v.as_string())};
        f.rotor = static_cast<int>(r.child("rotor").as_int());
        if (f.rotor < 0 || f.rotor >= sim::kRotorCount)
          r.child("rotor").fail("must be a rotor index 0.." + std::to_string(sim::kRotorCount - 1) +
                                " (sim/quadrotor.h: 0 front-right, counter-clockwise)");
        f.factor = r.get_double("factor", 0.0, detail::in_range(0.0, 1.0));
        f.probability = r.get_double("probability", 1.0, detail::in_range(0.0, 1.0));
        break;
      }
      case FaultKind::measurement_noise:
      case FaultKind::measurement_bias: {
        const bool noise = f.kind == FaultKind::measurement_noise;
        f.vehicles = read_vehicle_set(r, "vehicles");
        f.position_m = read_axes(r, noise ? "position_bound_m" : "position_m", sc.dims, noise);
        f.velocity_mps =
            read_axes(r, noise ? "velocity_bound_mps" : "velocity_mps", sc.dims, noise);
        break;
      }
      case FaultKind::clock_offset: {
        // R4 of docs/robust_design.md §8.1: the commit protocol decides from a message's stamp
        // whether it is a neighbour's latest; a clock ahead of the others makes an old message
        // look like the latest one, and its plans' times place the vehicle where it is not.
        // Nothing in the argument bounds that, so the run is refused rather than flown without
        // the guarantee it claims.
        if (controller::plan_commit_applies(sc.controller))
          r.child("kind").fail(
              "breaks the commit protocol's agreeing clocks (docs/robust_design.md §8.1 R4: a "
              "receiver could take an old message for the sender's latest and place its plans "
              "at the wrong times); fly it with controller.plan_commit=false (plans as received, "
              "no guarantee) or without controller.robust");
        f.vehicles = read_vehicle_set(r, "vehicles");
        Reader t = r.child("ticks");
        f.offset_ticks = t.as_int();
        if (f.offset_ticks < -100000 || f.offset_ticks > 100000)
          t.fail("must be within ±100000 ticks");
        break;
      }
      case FaultKind::radio_delay:
      case FaultKind::radio_loss:
      case FaultKind::radio_range: {
        f.vehicles = read_vehicle_set(r, "from");
        f.receivers = read_vehicle_set(r, "to");
        if (f.kind == FaultKind::radio_delay)
          f.delay_ticks = [&] {
            Reader t = r.child("ticks");
            const int64_t v = t.as_int();
            if (v < 0) t.fail("must be >= 0 (ticks)");
            if (v > 100000) t.fail("must be at most 100000 ticks");
            return v;
          }();
        if (f.kind == FaultKind::radio_loss)
          f.probability = r.req_double("probability", detail::in_range(0.0, 1.0));
        if (f.kind == FaultKind::radio_range) {
          f.range_m = r.req_double("range_m", detail::positive());
          // two vehicles are never closer than d_safe: a shorter range cuts every link for ever
          if (f.range_m < sc.controller.d_safe_m)
            r.child("range_m").fail("must be at least controller.d_safe_m (" +
                                    controller::num_text(sc.controller.d_safe_m) +
                                    " m): vehicles never come closer, so every link would be cut");
        }
        break;
      }
    }
    r.finish();
    sc.faults.push_back(f);
  }
}

}  // namespace detail
}  // namespace skein::cosim
