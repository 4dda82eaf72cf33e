// Sim-only ground truth, behind its own seam: read by tests, reports and campaigns, never by
// the control path. Hardware backends have none.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "brickkit/truth.hpp"

namespace brickkit {

class TruthSource {
 public:
  virtual ~TruthSource() = default;
  virtual std::vector<BrickTruth> Bricks() = 0;          // on the table or in the bin
  virtual std::map<std::string, int> BinContents() = 0;  // colour -> count in the bin
};

}  // namespace brickkit
