// runs.csv and state.json; see campaign_output.hpp.
#include "campaign_output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>

#include "flatquad/core/error.hpp"
#include "input_error.hpp"
#include "json_output.hpp"
#include "number_format.hpp"
#include "yaml_view.hpp"

namespace flatquad::cli::campaign {

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string csv_line(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) out += ',';
    const std::string& c = cells[i];
    if (c.find_first_of(",\"\r\n") == std::string::npos) {
      out += c;
      continue;
    }
    out += '"';
    for (const char ch : c) {
      if (ch == '"') out += '"';
      out += ch;
    }
    out += '"';
  }
  out += '\n';
  return out;
}

CsvTable parse_csv(const std::string& text, const std::string& file) {
  CsvTable table;
  std::size_t pos = 0;
  int line = 1;
  while (pos < text.size()) {
    // One record: cells up to an unquoted newline.
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false, was_quoted = false, ended = false;
    const int first_line = line;
    std::size_t i = pos;
    for (; i < text.size(); ++i) {
      const char c = text[i];
      if (quoted) {
        if (c == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            cell += '"';
            ++i;
          } else {
            quoted = false;
          }
        } else {
          if (c == '\n') ++line;
          cell += c;
        }
        continue;
      }
      if (c == '"') {
        if (!cell.empty() || was_quoted) {
          throw InputError({file, first_line, 0}, "a quote inside an unquoted CSV cell");
        }
        quoted = was_quoted = true;
      } else if (c == ',') {
        cells.push_back(cell);
        cell.clear();
        was_quoted = false;
      } else if (c == '\n') {
        ended = true;
        break;
      } else if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
        // CRLF: the '\n' ends the record
      } else {
        if (was_quoted) {
          throw InputError({file, first_line, 0}, "text after a quoted CSV cell");
        }
        cell += c;
      }
    }
    if (!ended) break;  // a cut-off last line: not part of the table
    cells.push_back(cell);
    ++line;
    pos = i + 1;
    if (table.header.empty() && table.rows.empty() && first_line == 1) {
      table.header = cells;
    } else {
      if (cells.size() != table.header.size()) {
        throw InputError({file, first_line, 0}, "expected " + std::to_string(table.header.size()) +
                                                    " cells, got " + std::to_string(cells.size()));
      }
      table.rows.push_back(std::move(cells));
    }
    table.complete_bytes = pos;
  }
  return table;
}

RowAppender::RowAppender(const std::string& path, long long keep_bytes) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int err = errno;
    throw Error("cannot write '" + path + "': " + std::strerror(err));
  }
  if (keep_bytes >= 0 && ::ftruncate(fd_, static_cast<off_t>(keep_bytes)) != 0) {
    const int err = errno;
    ::close(fd_);
    throw Error("cannot write '" + path + "': " + std::strerror(err));
  }
  last_sync_ = now_seconds();
}

RowAppender::~RowAppender() {
  if (fd_ >= 0) {
    ::fdatasync(fd_);
    ::close(fd_);
  }
}

void RowAppender::append(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error("cannot write '" + path_ + "': " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  const double t = now_seconds();
  if (t - last_sync_ >= 1.0) {
    ::fdatasync(fd_);
    last_sync_ = t;
  }
}

void RowAppender::sync() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (::fdatasync(fd_) != 0 && errno != EINVAL) {
    throw Error("cannot write '" + path_ + "': " + std::strerror(errno));
  }
  last_sync_ = now_seconds();
}

void shard_range(long long runs, long long index, long long count, long long* first,
                 long long* end) {
  // runs <= 1e9 and count <= 1e6 (flatquad-campaign's limits): the products fit in 64 bits.
  *first = index * runs / count;
  *end = (index + 1) * runs / count;
}

std::string state_json(const CampaignState& s) {
  const Json j = {{"format", "flatquad-campaign-state"},
                  {"version", 1},
                  {"hash", s.hash},
                  {"runs", s.runs},
                  {"shard", std::to_string(s.shard_index) + "/" + std::to_string(s.shard_count)},
                  {"first_run", s.first_run},
                  {"end_run", s.end_run},
                  {"runs_done", s.runs_done},
                  {"status", s.status}};
  return json_text(j);
}

CampaignState read_state(const std::string& path) {
  const std::string text = read_text_file(path, "campaign state file", 1u << 20);
  const YamlValue root = parse_document(text, path);
  const YamlMap m = root.map({"format", "version", "hash", "runs", "shard", "first_run", "end_run",
                              "runs_done", "status"});
  if (m.at("format").text() != "flatquad-campaign-state") {
    m.at("format").expected("flatquad-campaign-state");
  }
  (void)m.at("version").integer(1, 1);
  CampaignState s;
  s.hash = m.at("hash").text();
  s.runs = m.at("runs").integer(1, 1LL << 40);
  const YamlValue shard = m.at("shard");
  const std::string st = shard.text();
  const std::size_t slash = st.find('/');
  if (slash == std::string::npos) shard.expected("K/N");
  try {
    s.shard_index = std::stoll(st.substr(0, slash));
    s.shard_count = std::stoll(st.substr(slash + 1));
  } catch (const std::exception&) {
    shard.expected("K/N");
  }
  s.first_run = m.at("first_run").integer(0, s.runs);
  s.end_run = m.at("end_run").integer(s.first_run, s.runs);
  s.runs_done = m.at("runs_done").integer(0, s.end_run - s.first_run);
  s.status = m.at("status").choice({"running", "interrupted", "complete"});
  return s;
}

}  // namespace flatquad::cli::campaign
