// How the planner's NLPs lay out their constraint rows: consecutive blocks, each of one kind, made
// once by the problem's constructor and then the one source of the rows' offsets, bounds and names
// (ConstraintBounds, ConstraintName and the evaluation all read them from here). And where the
// problems place their joint limits.
#pragma once

#include <cassert>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace spingrasp {

/// Where an NLP bounds joint positions or speeds: on the spline's control points (linear in the
/// parameters, holds for all t by the convex hull) or only at the via points (the paper's way; the
/// dense check may then see overshoots between them).
enum class LimitPlacement { kControlPoints, kViaPoints };

template <typename Kind>
class RowLayout {
 public:
  /// Consecutive rows of one kind.
  struct Block {
    Kind kind;
    int offset = 0;  ///< its first row
    int count = 0;
    Eigen::VectorXd lower, upper;            ///< bounds of its rows
    std::function<std::string(int)> name;    ///< name of its row offset + i
    int end() const { return offset + count; }
  };

  /// Appends the next block (possibly empty) after the last.
  void Add(Kind kind, Eigen::VectorXd lower, Eigen::VectorXd upper, std::function<std::string(int)> name) {
    assert(lower.size() == upper.size());
    Block block{kind, size_, static_cast<int>(lower.size()), std::move(lower), std::move(upper), std::move(name)};
    size_ = block.end();
    blocks_.push_back(std::move(block));
  }
  /// The block of `kind`; of a kind with several blocks (one per step), the step-th (0-based).
  const Block& Get(Kind kind, int step = 0) const {
    for (const Block& block : blocks_)
      if (block.kind == kind && step-- == 0) return block;
    throw std::logic_error("RowLayout: no row block of kind " + std::to_string(static_cast<int>(kind)) +
                           " for that step");
  }
  int size() const { return size_; }
  void Bounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const {
    lower->resize(size_);
    upper->resize(size_);
    for (const Block& block : blocks_) {
      lower->segment(block.offset, block.count) = block.lower;
      upper->segment(block.offset, block.count) = block.upper;
    }
  }
  std::string Name(int i) const {
    if (i >= 0 && i < size_)
      for (const Block& block : blocks_)
        if (i < block.end()) return block.name(i - block.offset);
    return "invalid constraint " + std::to_string(i);
  }

 private:
  std::vector<Block> blocks_;  ///< in row order
  int size_ = 0;
};

}  // namespace spingrasp
