#pragma once
/// A run's energy ledger read back from its stats.jsonl: the sheet's energy at the last
/// frame, and the flows and the balance summed over every frame (`lamina info`).
#include <filesystem>

#include "lamina/physics/energy_ledger.hpp"

namespace lamina {

struct RunLedger {
  int frames = 0;        ///< lines read
  int last_frame = 0;    ///< the last line's frame
  EnergyState end;       ///< the sheet's energy at the last frame
  double change = 0.0;   ///< summed end − start: since the frame before the first line, J
  EnergyFlows flows;     ///< summed over the frames
  double balance = 0.0;  ///< summed (end − start) − work + dissipated, J
};

/// Reads the "energy" objects of a stats.jsonl. A line without one (a run written before
/// the ledger) is skipped; a torn last line ends the reading. Throws Error(Io) if the file
/// cannot be read.
RunLedger read_run_ledger(const std::filesystem::path& stats_jsonl);

}  // namespace lamina
