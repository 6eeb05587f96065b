// Scenario generators (`skein generate fleet|city`, docs/scenarios.md "Generated scenarios"):
// large fleets and maps as data, seeded, like every other scenario. Each returns the text of a
// scenario file (YAML) that the loader reads as it reads a hand-written one; a request whose
// vehicles or buildings cannot be placed is refused (skein::InputError) with the numbers that
// forbid it. Planar (dims 2), flown at 1 m, the fleet100 controller settings (nominal, multiplexed
// with one vehicle of every group per update entry).
#pragma once

#include <cstdint>
#include <string>

namespace skein::cosim {

// Formations of at most 10 in parallel lanes along +x, each a V led from (0, y_lane) to
// (length_m, y_lane), with seeded hexagon pillars in every lane's path.
struct FleetGenSpec {
  int vehicles = 100;          // in total, ≥ 1; groups of group_size, the last one smaller
  int group_size = 10;         // [1, 10]
  double spacing_m = 1.5;      // the V's slot spacing
  double lane_m = 20.0;        // lane to lane, centre to centre
  double length_m = 45.0;      // from the leaders' start to their targets
  int obstacles_per_lane = 1;  // [0, 3] hexagons (circumradius 1.5 m) per lane
  uint64_t seed = 1;           // the obstacles' placement and disturbances.seed
  double duration_s = 0.0;     // 0: twice the flight at v_max, at least 30 s, whole 10 s
};
std::string generate_fleet(const FleetGenSpec& spec);

// A V of `vehicles` flying through a city of box buildings placed at random (seeded) in the block
// between its start and its target, none overlapping another or the corridors around the start
// and the target.
struct CityGenSpec {
  int buildings = 20;            // [0, 2000]
  int vehicles = 5;              // [1, 10], one V
  double spacing_m = 2.0;        // the V's slot spacing
  double block_length_m = 80.0;  // the city's extent along x (the flight direction)
  double block_width_m = 40.0;   // and across it
  double building_size_m = 4.0;  // a building's footprint side, drawn in [0.5, 1] × this
  double street_m = 3.0;         // the least gap between two buildings
  uint64_t seed = 1;             // the buildings' placement and disturbances.seed
  double duration_s = 0.0;       // 0: twice the flight at v_max, at least 30 s, whole 10 s
};
std::string generate_city(const CityGenSpec& spec);

}  // namespace skein::cosim
