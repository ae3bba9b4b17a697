#include "sweep/ranks.hpp"

namespace granseg {

// granseg built without MPI: always a single rank.
RankSession::RankSession() = default;
RankSession::~RankSession() = default;
void RankSession::barrier() const {}

}  // namespace granseg
