/// An Eclipse Cyclone DDS participant for the interop test (ctest -R interop.cyclone): a DDS user
/// of another vendor, with the types idlc generated from idl/aquapath.idl (or, for the mismatch
/// check, from tests/interop/swapped.idl: DepthUpdate with seq and iteration swapped).
///
///   listen --run R --domain D --out FILE [--results N] [--timeout S] [--probe-writers]
///     reads DepthUpdate on aquapath/<R>/modem/tx/DepthUpdate (each sample's serialized size
///     included) and, with the full IDL, the results on aquapath/<R>/truth/SensorResult,
///     RobotResult and PlannerResult (docs/dds.md: the topic names the channel, no partition); ends once N results are
///     in and every writer it matched has gone (the run is over), on SIGINT/SIGTERM, or after S
///     seconds; writes what it saw to FILE (JSON). --probe-writers also creates two DepthUpdate
///     writers on aquapath/<R>/modem/tx/DepthUpdate that never write, one offering XCDR1 and one XCDR2, and records
///     which Fast DDS readers each matches (data representation).
///   compare OBSERVED REPORT [--swapped FILE] [--frame-overhead B]
///     checks OBSERVED (a listen of the full IDL) against the run's report.json: per node the
///     DepthUpdate frames and their bytes against the report's ledger, every node's result against
///     the report's runs; the mismatched reader (--swapped) matched by type name and read the
///     swapped fields (the limit docs/dds.md states). Prints every difference; exit 1 if any.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include AQUAPATH_CYCLONE_TYPES  // the header idlc generated (aquapath.h or swapped.h)

namespace {

using nlohmann::json;
std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop = true; }

[[noreturn]] void die(const std::string& what, dds_return_t rc) {
  std::fprintf(stderr, "aquapath-cyclone: %s: %s\n", what.c_str(), dds_strretcode(rc));
  std::exit(2);
}

dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) die(what, e);
  return e;
}

/// The topic of type T on a run's channel, as dds/topics.h names it: "aquapath/<run>/<channel>/T".
std::string channel_topic(const std::string& run, const std::string& channel, const std::string& type) {
  return "aquapath/" + run + "/" + channel + "/" + type;
}

/// The QoS aquapath's writers offer (docs/dds.md): reliable, keep-all, transient-local, so a
/// reader that matches late still receives every sample.
dds_qos_t* endpoint_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  // This process' probe writers are not the run's: a reader waits for the run's writers only.
  dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PROCESS);
  return q;
}

/// A reader and what it has matched so far.
struct Reader {
  dds_entity_t entity = 0;
  std::string topic;
  std::uint32_t matched_total = 0;
  std::uint32_t matched_now = 0;
  std::uint32_t incompatible = 0;
  int incompatible_policy = -1;
  void poll() {
    dds_subscription_matched_status_t m;
    if (dds_get_subscription_matched_status(entity, &m) == DDS_RETCODE_OK) {
      matched_total = m.total_count;
      matched_now = m.current_count;
    }
    dds_requested_incompatible_qos_status_t q;
    if (dds_get_requested_incompatible_qos_status(entity, &q) == DDS_RETCODE_OK && q.total_count > 0) {
      incompatible = q.total_count;
      incompatible_policy = static_cast<int>(q.last_policy_id);
    }
  }
  json status() const {
    return {{"topic", topic},
            {"matched_total", matched_total},
            {"incompatible_total", incompatible},
            {"incompatible_policy", incompatible_policy}};
  }
};

Reader make_reader(dds_entity_t participant, dds_entity_t sub, const dds_topic_descriptor_t* desc,
                   const std::string& name) {
  Reader r;
  r.topic = name;
  const dds_entity_t topic = check(dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr), name);
  dds_qos_t* q = endpoint_qos();
  r.entity = check(dds_create_reader(sub, topic, q, nullptr), std::string("reader of ") + name);
  dds_delete_qos(q);
  return r;
}

/// Every DepthUpdate sample waiting in the reader, with its serialized size (encapsulation
/// included: what Fast DDS put on the wire, what the channel emulator charges).
void take_depth_updates(const Reader& r, json& out) {
  constexpr std::uint32_t kBatch = 64;
  ddsi_serdata* data[kBatch];
  dds_sample_info_t info[kBatch];
  for (;;) {
    const dds_return_t n = dds_takecdr(r.entity, data, kBatch, info, DDS_ANY_STATE);
    if (n < 0) die("take DepthUpdate", n);
    for (dds_return_t i = 0; i < n; ++i) {
      if (info[i].valid_data) {
        aquapath_DepthUpdate s{};
        if (!ddsi_serdata_to_sample(data[i], &s, nullptr, nullptr)) {
          out.push_back({{"undecodable", true}, {"bytes", ddsi_serdata_size(data[i])}});
        } else {
          // Field names of the definition this program was built with (swapped.idl swaps two).
          out.push_back({{"src", s.src},
                         {"dst", s.dst},
                         {"seq", s.seq},
                         {"iteration", s.iteration},
                         {"phase", s.phase},
                         {"entries", s.entries._length},
                         {"bytes", ddsi_serdata_size(data[i])}});
          dds_sample_free(&s, &aquapath_DepthUpdate_desc, DDS_FREE_CONTENTS);
        }
      }
      ddsi_serdata_unref(data[i]);
    }
    if (n < static_cast<dds_return_t>(kBatch)) return;
  }
}

#ifdef AQUAPATH_CYCLONE_FULL
template <class T, class F>
std::size_t take_all(const Reader& r, F&& record) {
  constexpr std::size_t kBatch = 16;
  void* samples[kBatch] = {nullptr};
  dds_sample_info_t info[kBatch];
  std::size_t valid = 0;
  for (;;) {
    const dds_return_t n = dds_take(r.entity, samples, info, kBatch, kBatch);  // loaned samples
    if (n < 0) die(std::string("take ") + r.topic, n);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      record(*static_cast<const T*>(samples[i]));
      ++valid;
    }
    if (n > 0) dds_return_loan(r.entity, samples, n);
    if (n < static_cast<dds_return_t>(kBatch)) return valid;
  }
}

template <class Seq>
json doubles(const Seq& s) {
  json a = json::array();
  for (std::uint32_t i = 0; i < s._length; ++i) a.push_back(s._buffer[i]);
  return a;
}

/// Fast DDS puts its vendor id (1.15, eProsima) in the first two bytes of every GUID prefix.
bool fast_dds(const dds_guid_t& participant) { return participant.v[0] == 0x01 && participant.v[1] == 0x0f; }

/// How many readers of Fast DDS participants `writer` has matched right now.
std::uint32_t fast_dds_readers(dds_entity_t writer) {
  dds_instance_handle_t handles[64];
  const dds_return_t n = dds_get_matched_subscriptions(writer, handles, 64);
  std::uint32_t count = 0;
  for (dds_return_t i = 0; i < n && i < 64; ++i) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_subscription_data(writer, handles[i]);
    if (!e) continue;
    if (fast_dds(e->participant_key)) ++count;
    dds_builtintopic_free_endpoint(e);
  }
  return count;
}

/// A DepthUpdate writer offering only `representation`; it never writes.
dds_entity_t probe_writer(dds_entity_t pub, dds_entity_t topic, dds_data_representation_id_t representation) {
  dds_qos_t* q = endpoint_qos();
  dds_qset_data_representation(q, 1, &representation);
  const dds_entity_t w = check(dds_create_writer(pub, topic, q, nullptr), "probe writer");
  dds_delete_qos(q);
  return w;
}

int compare(const std::string& observed_path, const std::string& report_path, const std::string& swapped_path,
            int overhead);

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  return json::parse(in);
}
#endif

int listen(const std::string& run, int domain, const std::string& out_path, std::size_t results_expected,
           double timeout_s, bool probe) {
  const dds_entity_t participant =
      check(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr), "participant");
  const dds_entity_t sub = check(dds_create_subscriber(participant, nullptr, nullptr), "subscriber");
  const std::string updates = channel_topic(run, "modem/tx", "DepthUpdate");
  std::vector<Reader> readers;
  readers.push_back(make_reader(participant, sub, &aquapath_DepthUpdate_desc, updates));
  json observed = {{"depth_updates", json::array()}};
#ifdef AQUAPATH_CYCLONE_FULL
  readers.push_back(
      make_reader(participant, sub, &aquapath_SensorResult_desc, channel_topic(run, "truth", "SensorResult")));
  readers.push_back(
      make_reader(participant, sub, &aquapath_RobotResult_desc, channel_topic(run, "truth", "RobotResult")));
  readers.push_back(
      make_reader(participant, sub, &aquapath_PlannerResult_desc, channel_topic(run, "truth", "PlannerResult")));
  observed["sensor_results"] = json::array();
  observed["robot_results"] = json::array();
  observed["planner_results"] = json::array();
  dds_entity_t xcdr1 = 0, xcdr2 = 0;
  std::uint32_t xcdr1_fast = 0, xcdr2_fast = 0;
  if (probe) {
    const dds_entity_t pub = check(dds_create_publisher(participant, nullptr, nullptr), "publisher");
    const dds_entity_t topic =
        check(dds_create_topic(participant, &aquapath_DepthUpdate_desc, updates.c_str(), nullptr, nullptr), "topic");
    xcdr1 = probe_writer(pub, topic, DDS_DATA_REPRESENTATION_XCDR1);
    xcdr2 = probe_writer(pub, topic, DDS_DATA_REPRESENTATION_XCDR2);
  }
#else
  (void)results_expected;
  (void)probe;
#endif
  const dds_entity_t ws = check(dds_create_waitset(participant), "waitset");
  for (const Reader& r : readers) {
    const dds_entity_t cond = check(dds_create_readcondition(r.entity, DDS_ANY_STATE), "read condition");
    dds_waitset_attach(ws, cond, r.entity);
  }
  std::printf("ready\n");
  std::fflush(stdout);

  [[maybe_unused]] std::size_t results = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool timed_out = false;
  for (;;) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    for (Reader& r : readers) r.poll();  // before the take: a writer that left has delivered all it could
    take_depth_updates(readers[0], observed["depth_updates"]);
#ifdef AQUAPATH_CYCLONE_FULL
    results += take_all<aquapath_SensorResult>(readers[1], [&](const aquapath_SensorResult& s) {
      json depths = json::array();
      for (std::uint32_t i = 0; i < s.depths._length; ++i)
        depths.push_back({s.depths._buffer[i].node_index, s.depths._buffer[i].z_m});
      observed["sensor_results"].push_back({{"node", s.node},
                                            {"run", s.run},
                                            {"depths", depths},
                                            {"iterations", s.iterations},
                                            {"converged", s.converged},
                                            {"converged_at_s", s.converged_at_s},
                                            {"objectives", doubles(s.objectives)},
                                            {"rejected", s.rejected},
                                            {"failed", s.failed}});
    });
    results += take_all<aquapath_RobotResult>(readers[2], [&](const aquapath_RobotResult& s) {
      observed["robot_results"].push_back({{"node", s.node},
                                           {"run", s.run},
                                           {"path_x_m", doubles(s.path_x_m)},
                                           {"path_z_m", doubles(s.path_z_m)},
                                           {"done", s.done},
                                           {"failed", s.failed},
                                           {"message", s.message ? s.message : ""},
                                           {"dive_s", s.dive_s},
                                           {"arrived_s", s.arrived_s},
                                           {"rejected", s.rejected}});
    });
    results += take_all<aquapath_PlannerResult>(readers[3], [&](const aquapath_PlannerResult& s) {
      observed["planner_results"].push_back({{"node", s.node},
                                             {"run", s.run},
                                             {"planned", s.planned},
                                             {"sense_x_m", doubles(s.sense_x_m)},
                                             {"sense_z_m", doubles(s.sense_z_m)},
                                             {"message", s.message ? s.message : ""}});
    });
    if (probe) {
      xcdr1_fast = std::max(xcdr1_fast, fast_dds_readers(xcdr1));
      xcdr2_fast = std::max(xcdr2_fast, fast_dds_readers(xcdr2));
    }
    // The run is over once every result is in and every writer this reader matched has gone.
    const bool gone = std::all_of(readers.begin(), readers.end(),
                                  [](const Reader& r) { return r.matched_total > 0 && r.matched_now == 0; });
    if (results_expected > 0 && results >= results_expected && gone) break;
#endif
    if (g_stop) break;
    if (std::chrono::steady_clock::now() > deadline) {
      timed_out = true;
      break;
    }
  }
  json status = json::array();
  for (const Reader& r : readers) status.push_back(r.status());
  observed["readers"] = status;
  observed["timed_out"] = timed_out;
#ifdef AQUAPATH_CYCLONE_FULL
  if (probe) {
    // Offered-incompatible-QoS counts every reader of the topic that a writer cannot match: for the
    // XCDR2 one the readers that want XCDR1.
    dds_offered_incompatible_qos_status_t q1{}, q2{};
    dds_get_offered_incompatible_qos_status(xcdr1, &q1);
    dds_get_offered_incompatible_qos_status(xcdr2, &q2);
    observed["probe"] = {{"xcdr1_fast_dds_readers", xcdr1_fast},
                         {"xcdr2_fast_dds_readers", xcdr2_fast},
                         {"xcdr1_incompatible_total", q1.total_count},
                         {"xcdr2_incompatible_total", q2.total_count}};
  }
#endif
  dds_delete(participant);
  std::ofstream out(out_path);
  out << observed.dump(1) << "\n";
  if (!out) {
    std::fprintf(stderr, "aquapath-cyclone: cannot write %s\n", out_path.c_str());
    return 2;
  }
  std::fprintf(stderr, "aquapath-cyclone: %zu DepthUpdate samples%s\n", observed["depth_updates"].size(),
               timed_out ? " (timed out)" : "");
  return 0;
}

#ifdef AQUAPATH_CYCLONE_FULL
struct Checker {
  int failures = 0;
  template <class A, class B>
  void equal(const A& got, const B& want, const std::string& what) {
    if (got == want) return;
    ++failures;
    std::printf("DIFF %s: Cyclone read %s, report.json says %s\n", what.c_str(), json(got).dump().c_str(),
                json(want).dump().c_str());
  }
  void that(bool ok, const std::string& what) {
    if (ok) return;
    ++failures;
    std::printf("FAIL %s\n", what.c_str());
  }
};

int compare(const std::string& observed_path, const std::string& report_path, const std::string& swapped_path,
            int overhead) {
  const json obs = read_json(observed_path);
  const json report = read_json(report_path);
  Checker c;
  c.that(!obs.at("timed_out").get<bool>(), "the Cyclone reader ended on its own (every result in, every writer gone)");

  // The medium: every DepthUpdate frame each node transmitted, and its bytes, as the ledger has them.
  std::map<int, std::pair<long long, long long>> seen, ledger;  // node -> (frames, bytes)
  for (const json& f : obs.at("depth_updates")) {
    c.that(!f.contains("undecodable"), "every DepthUpdate sample decodes");
    auto& s = seen[f.value("src", -1)];
    s.first += 1;
    s.second += f.at("bytes").get<long long>() + overhead;
  }
  for (const json& run : report.at("runs")) {
    for (const json& cell : run.at("ledger_breakdown").at("cells")) {
      if (cell.at("type") != "DepthUpdate") continue;
      auto& l = ledger[cell.at("node").get<int>()];
      l.first += cell.at("frames_sent").get<long long>();
      l.second += cell.at("bytes_sent").get<long long>();
    }
  }
  c.that(!ledger.empty(), "the report's ledger has DepthUpdate frames (else this check proves nothing)");
  for (const auto& [node, l] : ledger) {
    c.equal(seen[node].first, l.first, "DepthUpdate frames sent by node " + std::to_string(node));
    c.equal(seen[node].second, l.second,
            "DepthUpdate bytes sent by node " + std::to_string(node) + " (CDR + overhead)");
  }
  for (const auto& [node, s] : seen)
    c.that(ledger.count(node) > 0, "node " + std::to_string(node) + " is in the ledger");

  // The results: each node's report for each sub-run, as the channel emulator put them in report.json.
  const json& runs = report.at("runs");
  std::size_t sensor_results = 0;
  for (const json& r : obs.at("sensor_results")) {
    const std::size_t k = r.at("run").get<std::size_t>() - 1;  // sub-runs count from 1
    c.that(k < runs.size(), "SensorResult of a sub-run the report has (run " + r.at("run").dump() + ")");
    if (k >= runs.size()) continue;
    ++sensor_results;
    const json& run = runs[k];
    const std::size_t n = run.at("sensors").size();
    const std::string who = "sub-run " + std::to_string(k) + " sensor " + std::to_string(r.at("node").get<int>());
    for (const json& d : r.at("depths")) {
      const std::size_t node = d[0].get<std::size_t>();
      const double z = d[1].get<double>();
      if (node < n) {
        c.equal(z, run.at("sensors")[node].at("z_m").get<double>(),
                who + " final depth of node " + std::to_string(node));
      } else if (run.at("algorithm") == "adaptive") {
        c.equal(z, run.at("sensing_points").at(node - n).at("z_m").get<double>(),
                who + " final depth of waypoint " + std::to_string(node - n));
      }
    }
    if (r.at("node") == run.at("sensors")[0].at("id")) {  // the first sensor decides the sweep
      c.equal(r.at("iterations").get<int>(), run.at("iterations").get<int>(), who + " iterations");
      c.equal(r.at("converged").get<bool>(), run.at("converged").get<bool>(), who + " converged");
      c.equal(r.at("converged_at_s").get<double>(), run.at("sim_time_converged_s").get<double>(),
              who + " converged at");
    }
  }
  std::size_t sensors_expected = 0;
  for (const json& run : runs) sensors_expected += run.at("sensors").size();
  c.equal(sensor_results, sensors_expected, "SensorResults read (one per sensor and sub-run)");
  long long rejected = 0;
  for (const json& r : obs.at("sensor_results")) rejected += r.at("rejected").get<long long>();
  long long rejected_report = 0;
  for (const json& run : runs) rejected_report += run.value("frames_rejected", 0LL);
  c.equal(rejected, rejected_report, "frames rejected (sum of the sensors')");
  std::size_t robot_results = 0;
  for (const json& r : obs.at("robot_results")) {
    const std::size_t k = r.at("run").get<std::size_t>() - 1;  // sub-runs count from 1
    if (k >= runs.size()) continue;
    ++robot_results;
    const json& path = runs[k].at("robot_path");
    const std::string who = "sub-run " + std::to_string(k) + " robot";
    c.equal(r.at("path_x_m").size(), path.size(), who + " path points");
    for (std::size_t i = 0; i < path.size() && i < r.at("path_x_m").size(); ++i) {
      c.equal(r.at("path_x_m")[i].get<double>(), path[i].at("x_m").get<double>(),
              who + " x of point " + std::to_string(i));
      c.equal(r.at("path_z_m")[i].get<double>(), path[i].at("z_m").get<double>(),
              who + " z of point " + std::to_string(i));
    }
    c.equal(r.at("dive_s").get<double>(), runs[k].at("sim_time_dive_s").get<double>(), who + " dive time");
    if (r.at("done").get<bool>()) {
      c.equal(r.at("arrived_s").get<double>(), runs[k].at("sim_time_s").get<double>(), who + " arrival time");
    }
  }
  std::size_t robots_expected = 0;
  for (const json& run : runs) robots_expected += run.at("algorithm") == "depth" ? 0 : 1;
  c.equal(robot_results, robots_expected, "RobotResults read (one per sub-run with the robot)");
  for (const json& r : obs.at("planner_results")) {
    const std::size_t k = r.at("run").get<std::size_t>() - 1;  // sub-runs count from 1
    if (k >= runs.size() || runs[k].at("algorithm") != "voronoi") continue;
    const json& pts = runs[k].at("sensing_points");
    c.equal(r.at("sense_x_m").size(), pts.size(), "planner sensing points");
    for (std::size_t i = 0; i < pts.size() && i < r.at("sense_x_m").size(); ++i) {
      c.equal(r.at("sense_x_m")[i].get<double>(), pts[i].at("x_m").get<double>(), "planner x " + std::to_string(i));
      c.equal(r.at("sense_z_m")[i].get<double>(), pts[i].at("z_m").get<double>(), "planner z " + std::to_string(i));
    }
  }

  // Data representation: Fast DDS 2.9 reads XCDR1 only; a Cyclone writer offering XCDR2 is refused.
  if (obs.contains("probe")) {
    const json& p = obs.at("probe");
    c.that(p.at("xcdr1_fast_dds_readers").get<int>() >= 1, "a Cyclone writer offering XCDR1 matched Fast DDS' reader");
    c.equal(p.at("xcdr2_fast_dds_readers").get<int>(), 0,
            "Fast DDS readers matched by a Cyclone writer offering XCDR2");
    c.that(
        p.at("xcdr2_incompatible_total").get<int>() >=
            p.at("xcdr1_incompatible_total").get<int>() + p.at("xcdr1_fast_dds_readers").get<int>(),
        "the XCDR2 writer reports offered-incompatible-QoS for every reader the XCDR1 one matched (" + p.dump() + ")");
  }

  // Type information: aquapath's endpoints announce none (docs/dds.md, "Type information"), so a
  // reader matches by type name, and one with seq and iteration swapped reads each frame's
  // iteration as its seq and its seq as its iteration, without notice. This pins that limit; the
  // check needs frames whose two fields differ.
  const json& frames = obs.at("depth_updates");
  if (!swapped_path.empty()) {
    const json u = read_json(swapped_path);
    std::multiset<int> seq, iteration, u_seq, u_iteration;
    for (const json& f : frames) seq.insert(f.value("seq", -1)), iteration.insert(f.value("iteration", -1));
    for (const json& f : u.at("depth_updates"))
      u_seq.insert(f.value("seq", -1)), u_iteration.insert(f.value("iteration", -1));
    c.that(seq != iteration, "the run's frames have seq different from iteration (else the swap is invisible)");
    c.equal(u.at("depth_updates").size(), frames.size(), "DepthUpdate samples read by the mismatched reader");
    c.that(u_seq == iteration && u_iteration == seq,
           "the mismatched reader read iteration as seq and seq as iteration");
  }
  if (c.failures == 0) {
    std::printf("OK: %zu DepthUpdate frames of %zu nodes, %zu sensor and %zu robot results equal report.json\n",
                frames.size(), seen.size(), sensor_results, robot_results);
  }
  return c.failures == 0 ? 0 : 1;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"aquapath-cyclone: a Cyclone DDS participant reading a run's medium and results (interop test)"};
  app.require_subcommand(1);
  std::string run, out;
  int domain = 0;
  std::size_t results = 0;
  double timeout_s = 60.0;
  bool probe = false;
  auto* l = app.add_subcommand("listen", "read the run's DepthUpdate frames (and results) into a JSON file");
  l->add_option("--run", run, "the run's name (the prefix of its topics)")->required();
  l->add_option("--domain", domain, "DDS domain")->required()->check(CLI::Range(0, 232));
  l->add_option("--out", out, "JSON file to write")->required();
  l->add_option("--results", results, "end once this many results are in and the run's writers have gone");
  l->add_option("--timeout", timeout_s, "seconds after which to end anyway")->check(CLI::Range(0.1, 3600.0));
  l->add_flag("--probe-writers", probe, "create an XCDR1 and an XCDR2 DepthUpdate writer (never writing)");
#ifdef AQUAPATH_CYCLONE_FULL
  std::string observed, report, swapped;
  int overhead = 8;
  auto* c = app.add_subcommand("compare", "compare a listen's file with the run's report.json");
  c->add_option("observed", observed)->required();
  c->add_option("report", report)->required();
  c->add_option("--swapped", swapped, "listen file of the mismatched reader (swapped.idl)");
  c->add_option("--frame-overhead", overhead, "the scenario's channel.frame_overhead_bytes");
#endif
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (l->parsed()) return listen(run, domain, out, results, timeout_s, probe);
#ifdef AQUAPATH_CYCLONE_FULL
    if (c->parsed()) return compare(observed, report, swapped, overhead);
#endif
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aquapath-cyclone: %s\n", e.what());
    return 2;
  }
  return 2;
}
