#pragma once
// A study's [sweep] table: one template test run at every combination of a few values
// (docs/study.md "Sweeps").
//
//   [sweep]
//   template = "t"                   the test it varies: [tests.t], its specimen, grading, material
//   cu = [1.1, 1.4, 2.5]             a key the template's tables set (test, then specimen,
//   relative_density = [0.3, 0.42]   grading, material: the first that sets it) ...
//   loading = ["CIDC", "CIUC"]
//   test.p0_kPa = [100, 400]         ... or a key named with its table: test., specimen.,
//                                    grading., material. (needed where the template leaves
//                                    the key to a default or to the shared [shear])
//
// expands, before the study is read, into one test per combination (the product, first key
// outermost), named "t-cu1_4-relative_density0_42-CIUC-p0_kPa100" (a test name is a config key: no dots): each a copy of [tests.t]
// with, where a value changes them, its own copy of the specimen, grading and material tables.
// Every value is then read and checked by the study's readers, and a wrong one is reported
// at the [sweep] line it came from. The template itself is not run.
#include <string>
#include <vector>

#include "config/config.hpp"
#include "core/expected.hpp"

namespace grainlab::study {

/// One swept key's value in a test: the key as written in [sweep] and its value as text.
struct SweepValue {
  std::string key;   ///< "cu", "relative_density", "test.p0_kPa"
  std::string text;  ///< "1.4", "CIUC"
  bool is_number = false;
  double number = 0;  ///< the value when it is a number
};

struct SweptTest {
  std::string name;                ///< the test's name (its folder)
  std::vector<SweepValue> values;  ///< in [sweep]'s key order
};

struct SweepExpansion {
  std::vector<SweptTest> tests;
  /// The template's tables that every swept test has its own copy of ("specimens.s"): used by
  /// the sweep even where no test names them (the study does not call them unused).
  std::vector<std::string> copied_tables;
};

/// Expands [sweep] in `c` (nothing when there is none): adds the tests and tables, removes the
/// template test. Errors name the [sweep] key's file and line.
Expected<SweepExpansion> expand_sweep(config::Config& c);

}  // namespace grainlab::study
