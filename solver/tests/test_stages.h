#pragma once
// A named stage for the whole-run tests (the name the scene loader would give it).

#include "embank/core/scene.h"

namespace embank::solver::testing {

/// A stage of `type` with the scene defaults, named "geostatic", "dynamic" or "settle".
inline StageSpec stage(StageType type, double duration) {
  StageSpec st;
  st.type = type;
  st.name = type == StageType::kDynamic ? "dynamic" : type == StageType::kSettle ? "settle" : "geostatic";
  st.duration = duration;
  return st;
}

}  // namespace embank::solver::testing
