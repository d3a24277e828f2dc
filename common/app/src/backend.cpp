#include "fjm/app/backend.hpp"

#include <fstream>
#include <optional>
#include <sstream>

#include "fjm/cli/exit_codes.hpp"
#include "fjm/nodes/sole_writer.hpp"
#include "fjm/transport/participant.hpp"
#include "fjm/transport/pubsub_of.hpp"
#ifdef FJM_HAVE_CYCLONEDDS
#include "fjm/cyclone/endpoints.hpp"
#include "fjm/cyclone/participant.hpp"
#endif

namespace fjm::app {

struct Backend::Impl {
  Dds vendor = Dds::FastDds;
  std::optional<transport::Participant> fast;
#ifdef FJM_HAVE_CYCLONEDDS
  std::optional<cyclone::Participant> cyclone;
#endif
};

Backend::Backend(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Backend::~Backend() = default;
Backend::Backend(Backend&&) noexcept = default;
Backend& Backend::operator=(Backend&&) noexcept = default;
Dds Backend::vendor() const { return impl_->vendor; }
int Backend::domain_id() const {
#ifdef FJM_HAVE_CYCLONEDDS
  if (impl_->cyclone) return impl_->cyclone->domain_id();
#endif
  return impl_->fast->domain_id();
}
std::optional<nodes::TimePoint> Backend::oldest_pending_handshake() const {
  if (!impl_->fast) return std::nullopt;
  const auto p = impl_->fast->oldest_pending_handshake();
  if (!p) return std::nullopt;
  return p->since;
}

namespace {

// Whether a Cyclone configuration keeps every transport on this host: its text names the
// loopback interface (deploy/cyclonedds_loopback.xml does). A heuristic: the warning below errs
// on the side of warning.
bool cyclone_loopback_only(const std::string& config) {
  std::string text = config;
  if (config.rfind("file://", 0) == 0) {
    std::ifstream in(config.substr(7));
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  return text.find("<NetworkInterface address=\"127.0.0.1\"") != std::string::npos &&
         text.find("<AllowMulticast>false</AllowMulticast>") != std::string::npos;
}

}  // namespace

Backend make_backend(const CommonOptions& o, const std::string& name) {
  auto impl = std::make_unique<Backend::Impl>();
  impl->vendor = o.dds;
  if (o.dds == Dds::FastDds) {
    impl->fast.emplace(make_participant(o, name));
    return Backend(std::move(impl));
  }
#ifdef FJM_HAVE_CYCLONEDDS
  if (!o.security.empty() && o.security != "none")
    throw ExitError(kExitUsage,
                    "--security with --dds cyclonedds is not supported yet: run the services on "
                    "Fast DDS (--dds fastdds) for DDS-Security (fjm-monitor reads a secured domain "
                    "with Cyclone)");
  cyclone::ParticipantOptions po;
  po.domain_id = o.domain >= 0 ? o.domain : transport::domain_from_env_or(0);
  po.config = resolve_cyclone_config(o);
  po.name = name;
  const char* uri = std::getenv("CYCLONEDDS_URI");
  spdlog::info("domain {}, Cyclone DDS, configuration {}", po.domain_id,
               !po.config.empty() ? po.config
                                  : std::string(uri && *uri ? uri : "(Cyclone defaults)") +
                                        " ($CYCLONEDDS_URI)");
  impl->cyclone.emplace(po);
  const std::string cfg = po.config.empty() ? std::string(uri ? uri : "") : po.config;
  if (!cyclone_loopback_only(cfg))
    spdlog::warn("DDS-Security is off and this participant's transport is not loopback-only: "
                 "any host on the network can join domain {} and command or impersonate the "
                 "services (DDS-Security needs --dds fastdds, see deploy/docs/security.md)",
                 po.domain_id);
  return Backend(std::move(impl));
#else
  (void)name;
  throw ExitError(kExitUsage, "--dds cyclonedds: this build has no Cyclone DDS backend (Cyclone "
                              "DDS was not installed when it was built)");
#endif
}

namespace {

using transport::PubSubOf;

MatchedStatus neutral(const eprosima::fastdds::dds::PublicationMatchedStatus& s) {
  return {s.current_count, s.current_count_change};
}
MatchedStatus neutral(const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) {
  return {s.current_count, s.current_count_change};
}
LivelinessStatus neutral(const eprosima::fastdds::dds::LivelinessChangedStatus& s) {
  return {s.alive_count, s.not_alive_count, s.alive_count_change, s.not_alive_count_change};
}
// A neutral callback as the Fast DDS one (empty stays empty).
template <class Status, class F>
std::function<void(const Status&)> adapt(const F& f) {
  if (!f) return {};
  return [f](const Status& s) { f(neutral(s)); };
}

#ifdef FJM_HAVE_CYCLONEDDS
template <class T>
class CycloneOutbox : public nodes::Outbox<T> {
 public:
  CycloneOutbox(cyclone::Participant& p, const std::string& topic, const transport::Qos& qos,
                cyclone::WriterEvents ev)
      : w_(p, topic, qos, std::move(ev)) {}
  bool publish(const T& s) override { return w_.write(s); }
  int matched() const override { return w_.matched_count(); }

 private:
  cyclone::Writer<T> w_;
};
template <class T>
class CycloneInbox : public nodes::Link {
 public:
  CycloneInbox(cyclone::Participant& p, const std::string& topic, const transport::Qos& qos,
               std::function<void(const T&)> cb, cyclone::ReaderEvents ev)
      : r_(p, topic, qos, std::move(cb), std::move(ev)) {}
  int matched() const override { return r_.matched_count(); }

 private:
  cyclone::Reader<T> r_;
};
#endif

}  // namespace

template <class T>
Outbox<T>::Outbox(Backend& b, const std::string& topic, const transport::Qos& qos, OutboxEvents ev)
    : topic_(topic) {
  Backend::Impl& i = b.impl();
#ifdef FJM_HAVE_CYCLONEDDS
  if (i.cyclone) {
    impl_ = std::make_unique<CycloneOutbox<T>>(*i.cyclone, topic, qos,
                                               cyclone::WriterEvents{std::move(ev.on_matched)});
    return;
  }
#endif
  impl_ = std::make_unique<DdsOutbox<T, typename PubSubOf<T>::type>>(
      *i.fast, topic, qos,
      transport::WriterEvents{
          adapt<eprosima::fastdds::dds::PublicationMatchedStatus>(ev.on_matched), {}});
}

template <class T>
Inbox<T>::Inbox(Backend& b, const std::string& topic, const transport::Qos& qos, Callback on_data,
                InboxEvents ev) {
  Backend::Impl& i = b.impl();
#ifdef FJM_HAVE_CYCLONEDDS
  if (i.cyclone) {
    impl_ = std::make_unique<CycloneInbox<T>>(
        *i.cyclone, topic, qos, std::move(on_data),
        cyclone::ReaderEvents{std::move(ev.on_matched), std::move(ev.on_liveliness_changed)});
    return;
  }
#endif
  // the nodes see which participant wrote each sample (fjm/nodes/sole_writer.hpp)
  auto with_source = [on = std::move(on_data)](const T& s) {
    nodes::Source src;
    src.known = transport::delivering_participant(src.prefix.data());
    nodes::SampleSourceScope scope(src);
    on(s);
  };
  impl_ = std::make_unique<DdsInbox<T, typename PubSubOf<T>::type>>(
      *i.fast, topic, qos, std::move(with_source),
      transport::ReaderEvents{
          adapt<eprosima::fastdds::dds::SubscriptionMatchedStatus>(ev.on_matched),
          adapt<eprosima::fastdds::dds::LivelinessChangedStatus>(ev.on_liveliness_changed)});
}

#define FJM_INSTANTIATE(T) \
  template class Outbox<fjm::T>; \
  template class Inbox<fjm::T>;
FJM_INSTANTIATE(TrialCommand)
FJM_INSTANTIATE(PlantState)
FJM_INSTANTIATE(ControlCommand)
FJM_INSTANTIATE(TrackingError)
FJM_INSTANTIATE(IterationSummary)
FJM_INSTANTIATE(LearningChunk)
FJM_INSTANTIATE(LearningCommitted)
FJM_INSTANTIATE(ResumeRequest)
FJM_INSTANTIATE(ResumeReply)
#undef FJM_INSTANTIATE

}  // namespace fjm::app
