#include "study/sweep.hpp"

#include <algorithm>
#include <cstdlib>
#include <set>

#include <fmt/format.h>

namespace grainlab::study {
namespace {

// The tables a swept key can change, in the order a bare key is looked up.
enum class Target { Test, Specimen, Grading, Material };
constexpr const char* target_names[] = {"test", "specimen", "grading", "material"};

struct SweepKey {
  std::string key;    ///< as written under [sweep]
  Target target = Target::Test;
  std::string leaf;   ///< the key inside the target table
  std::vector<std::string> texts;
};

// "1.4" → "1_4", "CIUC" → "CIUC", "a b/c" → "a_b_c": a value as part of a test's name, which is
// a config key (no dots: "1_1" as in the default study's "cu1_1") and a folder name.
std::string label(const std::string& text) {
  std::string s;
  for (char ch : text) s += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' ? ch : '_';
  return s;
}

}  // namespace

Expected<SweepExpansion> expand_sweep(config::Config& c) {
  if (!c.has("sweep")) return SweepExpansion{};
  if (!c.has("sweep.template"))
    return make_error("{}: [sweep] needs template = \"NAME\" (the test the sweep varies)", c.source_name());
  auto tmpl = c.string("sweep.template", "");
  if (!tmpl) return tmpl.error();
  const std::string T = *tmpl, tp = "tests." + T + ".";
  if (!c.has("tests." + T)) return make_error("{}: sweep.template: no [tests.{}] table", c.origin("sweep.template"), T);
  // The template's tables (each must name its specimen, grading and material to be swept).
  auto name_in = [&](const std::string& key) -> std::string {
    auto v = c.optional_string(key);
    return v && *v ? **v : std::string();
  };
  const std::string S = name_in(tp + "specimen");
  const std::string G = S.empty() ? "" : name_in("specimens." + S + ".grading");
  const std::string M = S.empty() ? "" : name_in("specimens." + S + ".material");
  const std::string table_of[] = {"tests." + T, "specimens." + S, "gradings." + G, "materials." + M};
  const bool table_known[] = {true, !S.empty(), !G.empty(), !M.empty()};

  std::vector<SweepKey> keys;
  for (const std::string& k : c.unknown_keys()) {
    if (k.rfind("sweep.", 0) != 0 || k == "sweep.template") continue;
    SweepKey sk;
    sk.key = k.substr(6);
    const auto dot = sk.key.find('.');
    if (dot != std::string::npos) {  // table-qualified
      const std::string q = sk.key.substr(0, dot);
      const auto it = std::find(std::begin(target_names), std::end(target_names), q);
      if (it == std::end(target_names))
        return make_error("{}: {}: expected a key of the template's tables, bare (cu) or named with its table "
                          "(test., specimen., grading., material.), got '{}'", c.origin(k), k, sk.key);
      sk.target = static_cast<Target>(it - std::begin(target_names));
      sk.leaf = sk.key.substr(dot + 1);
    } else {  // bare: the first of the template's tables that sets it
      sk.leaf = sk.key;
      bool found = false;
      for (int t = 0; t < 4 && !found; ++t)
        if (table_known[t] && c.has(table_of[t] + "." + sk.leaf)) sk.target = static_cast<Target>(t), found = true;
      if (!found)
        return make_error("{}: {}: the template test '{}' sets '{}' in none of its tables ([tests.{}], its specimen, "
                          "grading and material); name the table: test.{} (a [shear] key), specimen.{}, grading.{} "
                          "or material.{}", c.origin(k), k, T, sk.leaf, T, sk.leaf, sk.leaf, sk.leaf, sk.leaf);
    }
    if (!table_known[static_cast<int>(sk.target)])
      return make_error("{}: {}: the template test '{}' has no {} table to vary", c.origin(k), k, T,
                        target_names[static_cast<int>(sk.target)]);
    if (sk.target == Target::Test && (sk.leaf == "specimen" || sk.leaf == "index"))
      return make_error("{}: {}: a sweep varies values, not the test's '{}'", c.origin(k), k, sk.leaf);
    auto texts = c.element_texts(k);
    if (!texts) return texts.error();
    sk.texts = *texts;
    if (std::set<std::string>(sk.texts.begin(), sk.texts.end()).size() != sk.texts.size())
      return make_error("{}: {}: a value is given twice", c.origin(k), k);
    keys.push_back(std::move(sk));
  }
  if (keys.empty()) return make_error("{}: [sweep] names no key to vary (e.g. cu = [1.1, 1.4])", c.origin("sweep.template"));
  c.mark_used("sweep");

  std::size_t combos = 1;
  for (const auto& k : keys) combos *= k.texts.size();
  if (combos > 10000) return make_error("{}: [sweep] expands to {} tests (at most 10000)", c.origin("sweep.template"), combos);
  const bool copy_spec = std::any_of(keys.begin(), keys.end(), [](const SweepKey& k) { return k.target != Target::Test; });
  const bool copy_grading = std::any_of(keys.begin(), keys.end(), [](const SweepKey& k) { return k.target == Target::Grading; });
  const bool copy_material = std::any_of(keys.begin(), keys.end(), [](const SweepKey& k) { return k.target == Target::Material; });

  SweepExpansion out;
  std::vector<std::size_t> at(keys.size(), 0);  // the combination, first key outermost
  for (std::size_t n = 0; n < combos; ++n) {
    std::size_t rest = n;
    for (std::size_t k = keys.size(); k-- > 0;) at[k] = rest % keys[k].texts.size(), rest /= keys[k].texts.size();
    SweptTest st;
    st.name = T;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const SweepKey& sk = keys[k];
      const std::string& text = sk.texts[at[k]];
      SweepValue v{sk.key, text, false, 0};
      char* end = nullptr;
      const double x = std::strtod(text.c_str(), &end);
      if (!text.empty() && end == text.c_str() + text.size()) v.is_number = true, v.number = x;
      st.values.push_back(v);
      // Strings (loading = "CIUC") by value alone, numbers after their key.
      st.name += "-" + (v.is_number ? label(sk.leaf) : "") + label(text);
    }
    if (c.has("tests." + st.name) || c.has("specimens." + st.name))
      return make_error("{}: [sweep]: the test name '{}' of a combination is taken already", c.origin("sweep.template"), st.name);
    const std::string N = st.name;
    if (auto r = c.copy_table("tests." + T, "tests." + N); !r) return r.error();
    const std::string origin = c.origin("sweep.template") + " ([sweep] test " + N + ")";
    if (copy_spec) {
      if (auto r = c.copy_table("specimens." + S, "specimens." + N); !r) return r.error();
      c.set("tests." + N + ".specimen", N, origin);
    }
    if (copy_grading) {
      if (auto r = c.copy_table("gradings." + G, "gradings." + N); !r) return r.error();
      c.set("specimens." + N + ".grading", N, origin);
    }
    if (copy_material) {
      if (auto r = c.copy_table("materials." + M, "materials." + N); !r) return r.error();
      c.set("specimens." + N + ".material", N, origin);
    }
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const SweepKey& sk = keys[k];
      const std::string base = sk.target == Target::Test ? "tests." : sk.target == Target::Specimen ? "specimens."
                               : sk.target == Target::Grading ? "gradings." : "materials.";
      c.set_element(base + N + "." + sk.leaf, "sweep." + sk.key, at[k],
                    fmt::format("{} ([sweep] {} = {}, test {})", c.origin("sweep." + sk.key), sk.key, sk.texts[at[k]], N));
    }
    out.tests.push_back(std::move(st));
  }
  c.remove("tests." + T);  // the template is not run itself
  // The template's tables that every swept test has a copy of: another test may still use them,
  // so they are not marked used here; the study only does not call them unused.
  if (copy_spec) out.copied_tables.push_back("specimens." + S);
  if (copy_grading) out.copied_tables.push_back("gradings." + G);
  if (copy_material) out.copied_tables.push_back("materials." + M);
  return out;
}

}  // namespace grainlab::study
