#pragma once
// Measurements watch the run through this interface; the step loop knows nothing else
// about them. An observer sees the state after every step and decides itself when to act.
#include <filesystem>

#include <nlohmann/json_fwd.hpp>

namespace granseg {

class System;
class StateArchive;

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void start(const System&) {}
  virtual void after_step(const System&) = 0;
  virtual void finish(const System&) {}
  // Results: entries of summary.json and files in the output directory.
  virtual void write_summary(nlohmann::json&) const {}
  virtual void write_files(const std::filesystem::path&) const {}
  // Checkpoints: save or restore (the archive says which) whatever the observer has
  // accumulated. A restored observer is then given resume() instead of start(): it reopens
  // its files where the checkpoint left them, but must not reset what was restored.
  virtual void checkpoint(StateArchive&) {}
  virtual void resume(const System&) {}
};

}  // namespace granseg
