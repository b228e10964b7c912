// The finished outputs of a campaign directory, written the same way by a run and by merge:
// runs.csv sorted by run index, summary.json, campaign.yaml, state.json (each atomically), and
// the plots of scripts/plot_campaign.py.
#pragma once

#include <string>
#include <vector>

#include "campaign_output.hpp"
#include "campaign_spec.hpp"

namespace flatquad::cli::campaign {

/// Sorts the rows of `table` by their run index (column 0).
void sort_by_run(CsvTable* table);

/// Writes runs.csv, summary.json, campaign.yaml and state.json (status complete) into `dir`.
/// Throws flatquad::Error on I/O errors.
void write_results(const std::string& dir, const CampaignSpec& spec, const CsvTable& table,
                   CampaignState state);

/// Draws DIR/plots/ with scripts/plot_campaign.py ($FLATQUAD_PYTHON, else /usr/bin/python3, else
/// python3 from PATH). The script is found
/// through $FLATQUAD_PLOT_CAMPAIGN, then next to the executable's share/flatquad/, then in the
/// source tree the tool was built from. Returns "" when the plots were drawn, else why not.
std::string draw_plots(const std::string& dir);

}  // namespace flatquad::cli::campaign
