#pragma once
// Marks a test that this build or this processor cannot run, decided when the test registers:
//   TEST_CASE("..." * PLUSHIE_SKIP_UNLESS(AdmmSolver::available_face_lanes() >= 8, "no AVX-512 here"))
// doctest skips it; the suite's main prints "[skipped] NAME: REASON" and ctest reports it as skipped
// (tests/main.cpp), so a missing lane or width is never a silent pass.
#include <doctest/doctest.h>

#define PLUSHIE_SKIP_UNLESS(available, reason) doctest::skip(!(available)) * doctest::description(reason)
