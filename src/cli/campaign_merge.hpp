// `flatquad-campaign merge DIR... -o DIR`: the shards of one campaign joined into the
// directory a single run would have written (docs/campaign.md, "Shards and merge").
#pragma once

#include <string>
#include <vector>

#include "campaign_output.hpp"
#include "campaign_spec.hpp"

namespace flatquad::cli::campaign {

struct MergedCampaign {
  CampaignSpec spec;
  CsvTable table;  ///< every run, sorted by run index
};

/// Reads the shard directories and checks that they belong to one campaign (the same hash),
/// that no run is in two of them and that together they hold every run. Throws InputError
/// (exit 2) saying which directories and runs are at fault.
MergedCampaign merge_shards(const std::vector<std::string>& dirs);

}  // namespace flatquad::cli::campaign
