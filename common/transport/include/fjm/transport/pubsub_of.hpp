// PubSubOf<fjm::T>::type: the Fast DDS type support fastddsgen generates for each wire type
// (fjm::PlantState -> fjm::PlantStatePubSubType), for code that is written once over the types.
#pragma once

#include "fjm.h"
#include "fjmPubSubTypes.h"

namespace fjm::transport {

template <class T> struct PubSubOf;
#define FJM_PUBSUB_OF(T) template <> struct PubSubOf<fjm::T> { using type = fjm::T##PubSubType; };
FJM_PUBSUB_OF(TrialCommand)
FJM_PUBSUB_OF(PlantState)
FJM_PUBSUB_OF(ControlCommand)
FJM_PUBSUB_OF(TrackingError)
FJM_PUBSUB_OF(IterationSummary)
FJM_PUBSUB_OF(LearningChunk)
FJM_PUBSUB_OF(LearningCommitted)
FJM_PUBSUB_OF(ResumeRequest)
FJM_PUBSUB_OF(ResumeReply)
#undef FJM_PUBSUB_OF

}  // namespace fjm::transport
