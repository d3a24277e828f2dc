#include "fjm/cyclone/participant.hpp"

#include <sched.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>

#include "participant_core.hpp"

namespace fjm::cyclone {

namespace {

constexpr int kMaxDomainId = 232;

// The domains this process created with an explicit configuration (dds_create_domain), shared by
// every participant of the same domain id and deleted with the last of them. A second
// configuration for a domain that exists is refused: Cyclone has one configuration per domain.
struct Domains {
  struct Entry {
    dds_entity_t domain = 0;
    std::string config;
    int users = 0;
  };
  std::mutex mutex;
  std::map<int, Entry> entries;
};
Domains& domains() {
  static Domains d;
  return d;
}

void acquire_domain(int id, const std::string& config) {
  Domains& d = domains();
  std::lock_guard<std::mutex> lock(d.mutex);
  auto it = d.entries.find(id);
  if (it != d.entries.end()) {
    if (it->second.config != config)
      throw TransportError("Cyclone DDS domain " + std::to_string(id) +
                           " already runs in this process with another configuration");
    ++it->second.users;
    return;
  }
  const dds_entity_t dom = dds_create_domain(static_cast<dds_domainid_t>(id), config.c_str());
  if (dom < 0)
    throw TransportError("Cyclone DDS could not create domain " + std::to_string(id) +
                         " with the configuration '" + config + "': " + dds_strretcode(dom) +
                         " (a missing file or an invalid element: Cyclone's log says which)");
  d.entries[id] = {dom, config, 1};
}

void release_domain(int id, const std::string& config) {
  (void)config;
  Domains& d = domains();
  std::lock_guard<std::mutex> lock(d.mutex);
  auto it = d.entries.find(id);
  if (it == d.entries.end() || --it->second.users > 0) return;
  dds_delete(it->second.domain);
  d.entries.erase(it);
}

// The calling thread's scheduling policy and priority (SCHED_OTHER, 0 if unknown).
struct ThreadSched {
  int policy = SCHED_OTHER;
  int priority = 0;
};
// The housekeeping threads' SCHED_FIFO priority under a real-time `priority` (two below it), or 0:
// no room below the period thread (priority - 1), normal scheduling.
int housekeeping_priority(int priority) { return priority >= 3 ? priority - 2 : 0; }

ThreadSched calling_thread_sched() {
  ThreadSched t;
  sched_param sp{};
  const int policy = sched_getscheduler(0);
  if (policy >= 0 && sched_getparam(0, &sp) == 0) t = {policy, sp.sched_priority};
  return t;
}

}  // namespace

std::string effective_config(const std::string& config) {
  std::string c = kFixedConfig;
  std::string rest = config;
  if (rest.empty())
    if (const char* env = std::getenv("CYCLONEDDS_URI"); env && *env) rest = env;
  if (!rest.empty()) c += "," + rest;
  const ThreadSched t = calling_thread_sched();
  if (const std::string rt = realtime_threads_config(t.policy, t.priority); !rt.empty()) c += "," + rt;
  return c;
}

std::string realtime_threads_config(int policy, int priority) {
  if (policy != SCHED_FIFO && policy != SCHED_RR) return {};
  const int hk = housekeeping_priority(priority);
  const std::string sched = hk > 0 ? "<Class>realtime</Class><Priority>" + std::to_string(hk) + "</Priority>"
                                   : "<Class>timeshare</Class><Priority>0</Priority>";
  std::string x = "<CycloneDDS><Domain Id=\"any\"><Threads>";
  for (const char* name : {"tev", "gc", "dq.builtins"})
    x += std::string("<Thread Name=\"") + name + "\"><Scheduling>" + sched + "</Scheduling></Thread>";
  return x + "</Threads></Domain></CycloneDDS>";
}

bool shared_memory_enabled(const std::string& config) {
  // The fragments of a configuration list (comma-separated: file:// URIs or XML text); a later
  // fragment overrides an earlier one, so the last one that sets SharedMemory/Enable decides.
  static const std::regex enable(R"(<SharedMemory>(?:(?!</SharedMemory>)[\s\S])*?<Enable>\s*(true|false)\s*</Enable>)",
                                 std::regex::icase);
  bool on = false;
  std::stringstream list(config);
  std::string part;
  while (std::getline(list, part, ',')) {
    std::string text = part;
    if (part.rfind("file://", 0) == 0) {
      std::ifstream f(part.substr(7));
      if (!f) continue;  // Cyclone itself reports a file it cannot read
      text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
    std::smatch m;
    for (auto it = text.cbegin(); std::regex_search(it, text.cend(), m, enable); it = m.suffix().first)
      on = m[1].str().size() == 4;  // "true" (any case)
  }
  return on;
}

namespace detail {
ParticipantCore::~ParticipantCore() {
  if (participant > 0) dds_delete(participant);  // its topics, readers and writers with it
}
}  // namespace detail

namespace {
// Owns the domain reference of a participant created with an explicit configuration.
struct CoreWithDomain : detail::ParticipantCore {
  std::string config;
  ~CoreWithDomain() {
    if (participant > 0) dds_delete(participant);
    participant = 0;
    release_domain(domain_id, config);
  }
};
}  // namespace

Participant::Participant(const ParticipantOptions& o) {
  if (o.domain_id < 0 || o.domain_id > kMaxDomainId)
    throw TransportError("DDS domain id " + std::to_string(o.domain_id) + " out of range 0.." +
                         std::to_string(kMaxDomainId));
  const std::string config = effective_config(o.config);
  acquire_domain(o.domain_id, config);
  auto core = std::make_shared<CoreWithDomain>();
  core->domain_id = o.domain_id;
  core->config = config;
  core->shared_memory = shared_memory_enabled(config);
  if (const ThreadSched t = calling_thread_sched(); !realtime_threads_config(t.policy, t.priority).empty())
    spdlog::info("Cyclone DDS housekeeping threads (tev, gc, dq.builtins) at {}, below the "
                 "receive threads (real-time priority {}, inherited)",
                 housekeeping_priority(t.priority) > 0
                     ? "SCHED_FIFO " + std::to_string(housekeeping_priority(t.priority))
                     : std::string("normal scheduling"),
                 t.priority);
  if (core->shared_memory)
    spdlog::info("Cyclone DDS shared memory (iceoryx) on: fjm/plant_state and fjm/control_command "
                 "use it, the other topics the network");
  dds_qos_t* qos = nullptr;
  if (!o.name.empty()) {
    qos = dds_create_qos();
    dds_qset_entity_name(qos, o.name.c_str());
  }
  const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), qos, nullptr);
  if (qos) dds_delete_qos(qos);
  if (p < 0) {
    core->participant = 0;
    throw TransportError(std::string("Cyclone DDS could not create a participant on domain ") +
                         std::to_string(o.domain_id) + ": " + dds_strretcode(p) +
                         " (the configuration in $CYCLONEDDS_URI or --profile? Cyclone's log says why)");
  }
  core->participant = p;
  core_ = std::move(core);
}

Participant::Participant(int domain_id, const std::string& config)
    : Participant(ParticipantOptions{domain_id, config, {}}) {}
Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;

int Participant::domain_id() const { return core_->domain_id; }
dds_entity_t Participant::raw() const { return core_->participant; }

dds_entity_t Participant::topic(const std::string& name, const dds_topic_descriptor_t* desc) {
  std::lock_guard<std::mutex> lock(core_->mutex);
  auto it = core_->topics.find(name);
  if (it != core_->topics.end()) {
    if (it->second.second != desc)
      throw TransportError("topic '" + name + "' already exists with type " +
                           it->second.second->m_typename + ", not " + desc->m_typename);
    return it->second.first;
  }
  const dds_entity_t t = dds_create_topic(core_->participant, desc, name.c_str(), nullptr, nullptr);
  if (t < 0)
    throw TransportError("Cyclone DDS could not create topic '" + name + "': " + dds_strretcode(t));
  core_->topics.emplace(name, std::make_pair(t, desc));
  return t;
}

}  // namespace fjm::cyclone
