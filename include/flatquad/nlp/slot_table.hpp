// SlotTable: one value slot per distinct (row, col) entry of a sparse matrix, numbered in the
// order of first use, and the coordinate-form pattern (nlp::Sparsity) they make. An NLP builds
// its Jacobian and Hessian structures with it once, at construction; its callbacks then add
// values into preassigned slots without searching.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "flatquad/nlp/problem.hpp"

namespace flatquad::nlp {

class SlotTable {
 public:
  /// A `rows` x `cols` matrix; `symmetric` (rows == cols): entries are kept in the lower
  /// triangle (row >= col), as Hessian patterns are.
  SlotTable(int rows, int cols, bool symmetric = false)
      : rows_(rows), cols_(cols), symmetric_(symmetric) {
    const std::size_t r = static_cast<std::size_t>(rows), c = static_cast<std::size_t>(cols);
    entries_ = symmetric ? r * (r + 1) / 2 : r * c;
    dense_ = entries_ <= kDenseIndexLimit;
  }

  /// The slot of (row, col); a new one when the entry is new. Symmetric tables take either
  /// triangle and store the lower one.
  int slot(int row, int col) {
    if (symmetric_ && row < col) std::swap(row, col);
    const std::size_t key = key_of(row, col);
    if (dense_) {
      if (index_.empty()) index_.assign(entries_, -1);  // on first use
      int& s = index_[key];
      if (s < 0) s = add(row, col);
      return s;
    }
    const auto [it, inserted] = map_.try_emplace(static_cast<std::int64_t>(key), 0);
    if (inserted) it->second = add(row, col);
    return it->second;
  }

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return pattern_.nonzeros(); }
  const Sparsity& pattern() const { return pattern_; }

  /// Frees the lookup and hands over the pattern; the table is done (no slot() after it).
  Sparsity release() {
    forget_lookup();
    return std::move(pattern_);
  }
  /// Frees the lookup and keeps the pattern (pattern() stays valid); the table is done.
  void forget_lookup() {
    index_.clear();
    index_.shrink_to_fit();
    map_.clear();
  }

 private:
  // Up to this many possible entries the lookup is a dense array (16 MB of ints); beyond, a
  // hash map. Either way the slots come out in the same order.
  static constexpr std::size_t kDenseIndexLimit = std::size_t{1} << 22;

  std::size_t key_of(int row, int col) const {
    const auto r = static_cast<std::size_t>(row), c = static_cast<std::size_t>(col);
    return symmetric_ ? r * (r + 1) / 2 + c : r * static_cast<std::size_t>(cols_) + c;
  }
  int add(int row, int col) {
    pattern_.rows.push_back(row);
    pattern_.cols.push_back(col);
    return pattern_.nonzeros() - 1;
  }

  int rows_ = 0, cols_ = 0;
  bool symmetric_ = false;
  std::size_t entries_ = 0;  ///< possible entries
  bool dense_ = true;
  std::vector<int> index_;
  std::unordered_map<std::int64_t, int> map_;
  Sparsity pattern_;
};

}  // namespace flatquad::nlp
