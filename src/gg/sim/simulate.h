// `garmentgen simulate` as a library call: read a garment and a body (any unit, the same for both),
// weld the garment for simulation, drape it, and publish draped.obj, simulation.glb, stats.json and
// turntable.png into an output directory all at once.
#pragma once

#include <filesystem>
#include <string>

#include "gg/sim/drape.h"

namespace gg::sim {

struct SimulateOptions {
  std::filesystem::path garment, body, out;
  std::string units;  // "m", "dm", "cm", "mm" or empty (inferred from the garment's size)
  std::string body_units;  // the body's unit; empty: the garment's
  std::string pin;    // a file of vertex indices, a group name (drape.h) or empty
  DrapeOptions drape;
  int turntable_views = 8;
  int picture_size = 384;
};

struct SimulateSummary {
  std::string unit;       // unit of the garment file
  bool unit_inferred = true;
  std::string body_unit;  // unit of the body file
  int vertices = 0;       // welded garment vertices simulated
  int frames_run = 0;
  bool reached_static = false;
  FrameStats final;       // last frame's statistics
  double penetrating_fraction = 0;
};

// Runs the whole command. Inputs are validated first (InvalidInputError / IoError name the file);
// nothing is written to `out` unless every output was produced.
SimulateSummary run_simulate(const SimulateOptions& options);

}  // namespace gg::sim
