// The files of a campaign's output directory besides summary.json (docs/campaign.md,
// "Outputs"): runs.csv, appended one complete line per run while the campaign runs and rewritten
// sorted by run index at the end, and state.json, the small record that makes a directory
// resumable and mergeable.
#pragma once

#include <mutex>
#include <string>
#include <vector>

namespace flatquad::cli::campaign {

/// One CSV line with its newline; a cell holding a comma, a quote or a line break is quoted
/// (RFC 4180), others are written as they are.
std::string csv_line(const std::vector<std::string>& cells);

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Bytes of the text that hold the header and the complete rows (a last line without its
  /// newline, cut off by an interruption, is not one of them).
  std::size_t complete_bytes = 0;
};

/// Parses CSV text whose rows have the header's number of cells. A last line without a newline
/// is left out (see complete_bytes); any other malformed line throws InputError naming
/// `file`:line.
CsvTable parse_csv(const std::string& text, const std::string& file);

/// Appends complete lines to a file, each with one write(2) call sequence under a lock, and
/// makes them durable (fdatasync) at most once per second and on sync().
class RowAppender {
 public:
  /// Opens `path` for appending (creating it); when `keep_bytes` >= 0 the file is first cut to
  /// that size (dropping a partial last line). Throws flatquad::Error.
  RowAppender(const std::string& path, long long keep_bytes);
  RowAppender(const RowAppender&) = delete;
  RowAppender& operator=(const RowAppender&) = delete;
  ~RowAppender();

  /// Thread-safe. Throws flatquad::Error when the write fails.
  void append(const std::string& line);
  void sync();

 private:
  std::string path_;
  int fd_ = -1;
  double last_sync_ = 0.0;
  std::mutex mutex_;
};

/// The run indices [first, end) of shard `index` of `count` over `runs` runs: contiguous
/// blocks, floor(index runs / count) to floor((index + 1) runs / count).
void shard_range(long long runs, long long index, long long count, long long* first,
                 long long* end);

/// state.json.
struct CampaignState {
  std::string hash;
  long long runs = 0;         ///< of the whole campaign
  long long shard_index = 0;  ///< 0-based
  long long shard_count = 1;
  long long first_run = 0;  ///< this directory's runs: [first_run, end_run)
  long long end_run = 0;
  long long runs_done = 0;
  std::string status;  ///< "running", "interrupted" or "complete"
};

std::string state_json(const CampaignState& state);
/// Reads state.json. Throws InputError (file:line:column) when it is not one.
CampaignState read_state(const std::string& path);

}  // namespace flatquad::cli::campaign
