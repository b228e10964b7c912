// summary.json of a campaign (docs/campaign.md, "summary.json"), computed from the rows of
// runs.csv only, so that one run of the whole campaign and its shards merged give the same
// bytes (apart from the statistics of the `*_seconds` columns).
#pragma once

#include <string>

#include "campaign_output.hpp"
#include "campaign_spec.hpp"

namespace flatquad::cli::campaign {

/// The summary of `table` (runs.csv of `spec`, rows sorted by run index). `shard` is "K/N" for
/// the summary of one shard of several, "" otherwise.
std::string summary_json(const CampaignSpec& spec, const CsvTable& table, const std::string& shard);

/// The lines flatquad-campaign prints at the end: per controller and solver, failures and the
/// main statistics.
std::string summary_text(const CampaignSpec& spec, const CsvTable& table);

}  // namespace flatquad::cli::campaign
