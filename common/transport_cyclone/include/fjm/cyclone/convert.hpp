// The wire types of both vendors' generators for the same idl/fjm.idl: fastddsgen's C++ classes
// (fjm::PlantState, "fjm.h" of fjm_idl_types) and idlc's C structs (fjm_PlantState,
// "cyclone/fjm.h" of fjm_idl_cyclone_c), field by field.
//
// to_c(cpp, c): c refers to cpp's sequences and unbounded strings (no copy): valid while cpp
// lives and is not changed, for dds_write. Bounded strings are copied (at most their bound).
// from_c(c, cpp): a deep copy into cpp.
#pragma once

#include "cyclone/fjm.h"  // idlc (C): fjm_PlantState, fjm_PlantState_desc, ...
#include "fjm.h"          // fastddsgen (C++): fjm::PlantState, ...

namespace fjm::cyclone {

#define FJM_CYCLONE_CONVERT(T) \
  void to_c(const fjm::T& cpp, fjm_##T& c); \
  void from_c(const fjm_##T& c, fjm::T& cpp);
FJM_CYCLONE_CONVERT(TrialCommand)
FJM_CYCLONE_CONVERT(PlantState)
FJM_CYCLONE_CONVERT(ControlCommand)
FJM_CYCLONE_CONVERT(TrackingError)
FJM_CYCLONE_CONVERT(IterationSummary)
FJM_CYCLONE_CONVERT(LearningChunk)
FJM_CYCLONE_CONVERT(LearningCommitted)
FJM_CYCLONE_CONVERT(ResumeRequest)
FJM_CYCLONE_CONVERT(ResumeReply)
#undef FJM_CYCLONE_CONVERT

// The idlc type of an fjm C++ type: CType<fjm::PlantState>::type is fjm_PlantState.
template <class T> struct CType;
#define FJM_CYCLONE_CTYPE(T) \
  template <> struct CType<fjm::T> { using type = fjm_##T; static const dds_topic_descriptor_t* desc() { return &fjm_##T##_desc; } };
FJM_CYCLONE_CTYPE(TrialCommand)
FJM_CYCLONE_CTYPE(PlantState)
FJM_CYCLONE_CTYPE(ControlCommand)
FJM_CYCLONE_CTYPE(TrackingError)
FJM_CYCLONE_CTYPE(IterationSummary)
FJM_CYCLONE_CTYPE(LearningChunk)
FJM_CYCLONE_CTYPE(LearningCommitted)
FJM_CYCLONE_CTYPE(ResumeRequest)
FJM_CYCLONE_CTYPE(ResumeReply)
#undef FJM_CYCLONE_CTYPE

}  // namespace fjm::cyclone
