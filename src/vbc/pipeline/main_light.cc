#include "vbc/pipeline/main_light.h"

#include <fmt/format.h>

#include <map>

#include "vbc/database/catalog.h"
#include "vbc/pipeline/shadow_light.h"

namespace vbc {

Json WriteMainLight(const std::vector<std::string>& sequences, Database* db) {
  std::map<std::string, int> ids;
  for (const SequenceInfo& s : db->Sequences()) ids[s.name] = s.id;
  std::map<int, Json> records;  // sequence id -> its record, of the run's sequences with votes
  for (auto& [id, record] : db->Segmentations()) records[id] = std::move(record);

  // Every vote of the run's sequences.
  std::vector<int> voted;
  std::vector<ShadowLightVote> votes;
  for (const std::string& name : sequences) {
    const auto id = ids.find(name);
    if (id == ids.end() || !records.count(id->second) || !records[id->second].contains(kShadowVotesKey)) continue;
    const std::string source = fmt::format("{} segmentation_sequences '{}'", db->folder().string(), name);
    const std::vector<ShadowLightVote> mine = ShadowLightVotesFromJson(records[id->second][kShadowVotesKey], source);
    votes.insert(votes.end(), mine.begin(), mine.end());
    voted.push_back(id->second);
  }
  if (voted.empty()) return Json::object();

  Json estimate;
  EstimateShadowLight(votes, &estimate);
  for (int id : voted) {
    records[id][kMainLightKey] = estimate;
    db->WriteSegmentation(id, records[id]);
  }
  return estimate;
}

}  // namespace vbc
