#include "schema/outputs.hpp"

namespace grainlab::schema {

Expected<OutputsDef> read_outputs(config::Config& c, const std::string& table) {
  using config::Range;
  const std::string t = table + ".";
  OutputsDef o;
  auto snaps = c.numbers(t + "snapshots", o.snapshot_strains, Range::closed(0, 0.9));
  if (!snaps) return snaps.error();
  o.snapshot_strains = *snaps;
  auto contacts = c.boolean(t + "contact_network", o.contact_network);
  if (!contacts) return contacts.error();
  o.contact_network = *contacts;
  auto every = c.number(t + "checkpoint_every_s", o.checkpoint_every_s, Range::positive());
  if (!every) return every.error();
  o.checkpoint_every_s = *every;
  return o;
}

nlohmann::json outputs_json(const OutputsDef& o) {
  return {{"snapshots", o.snapshot_strains},
          {"contact_network", o.contact_network},
          {"checkpoint_every_s", o.checkpoint_every_s}};
}

}  // namespace grainlab::schema
