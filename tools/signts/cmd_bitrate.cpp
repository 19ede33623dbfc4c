// SPDX-License-Identifier: MIT
// signts bitrate: per-PID bitrates on the PCR time base, budget checks,
// CSV output, a PNG or SVG chart, and the TS cost of a motion stream (docs/tools/bitrate.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "chart_loader.hpp"
#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "motion_cost.hpp"
#include "signts/core/file.hpp"
#include "signts/report/bitrate_chart.hpp"
#include "signts/ts/bitrate.hpp"
#include "signts/ts/mux.hpp"
#include "ts_io_options.hpp"

namespace signts::tools {

namespace {
double kbps(double bps) { return round_to(bps / 1000, 3); }

std::string fmt_rate(double bps) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f k", bps / 1000);
  return b;
}

core::Result<std::vector<ts::Budget>> budgets_from(const ArgParser& args) {
  std::vector<ts::Budget> out;
  for (const std::string& b : args.get_all("budget")) {
    SIGNTS_ASSIGN_OR_RETURN(const ts::Budget v, ts::parse_budget(b));
    out.push_back(v);
  }
  if (auto f = args.get("budget-file")) {
    SIGNTS_ASSIGN_OR_RETURN(const std::string text, core::read_text_file(*f));
    auto list = ts::parse_budget_file(text);
    if (!list) return list.error().in_file(*f);
    out.insert(out.end(), list->begin(), list->end());
  }
  return out;
}

// --stream: the options of a TS measurement would be ignored, so they are
// refused; a motion= budget is checked against the predicted peak.
int predict(const ArgParser& args, const std::string& path) {
  if (!args.positionals().empty())
    return fail(
        "bitrate",
        "--stream predicts a motion stream's cost: give no input TS too (" + args.positionals()[0] + ")",
        kExitUsage);
  for (const char* o : {"csv", "plot", "window", "program", "ts-rate", "average"})
    if (args.has(o))
      return fail("bitrate", std::string("--") + o + " measures a TS: it does not go with --stream",
                  kExitUsage);
  auto budgets = budgets_from(args);
  if (!budgets) return fail("bitrate", budgets.error(), kExitUsage);
  for (const ts::Budget& b : *budgets)
    if (!b.motion)
      return fail("bitrate", "with --stream only a motion=RATE budget applies (the stream has no PID yet)",
                  kExitUsage);
  auto in = motion_cost_input(path, args);
  if (!in)
    return fail("bitrate", in.error(),
                in.error().code == core::ErrorCode::InvalidConfig ? kExitUsage : kExitBadInput);
  std::vector<ts::UnitCost> units;
  for (std::size_t i = 0; i < in->sizes.size(); ++i) units.push_back({in->sizes[i], in->pts_offsets_90k[i]});
  auto c = ts::predict_motion_cost(units, in->duration_s);  // 0 (unknown): the span of the PTS
  if (!c) return fail("bitrate", c.error().in_file(path), kExitBadInput);
  std::string broken;
  for (const ts::Budget& b : *budgets)
    if (c->peak_ts_bps > b.bps && broken.empty()) {
      char line[200];
      std::snprintf(line, sizeof line,
                    "%s: the predicted TS peak of %.1f kbit/s is over the motion budget of %.1f kbit/s",
                    path.c_str(), c->peak_ts_bps / 1000, b.bps / 1000);
      broken = line;
    }
  if (args.has("json")) {
    Json j = json_report("bitrate");
    j["input"] = path;
    j["stream"] = path;
    j["fps"] = round_to(in->fps, 6);
    j["units"] = c->units;  // PES: a packed v4 PES carries several units
    j["pes"] = c->units;
    j["units_per_s"] = round_to(c->fps, 6);
    j["payload_kbps"] = kbps(c->payload_bps);
    j["pes_kbps"] = kbps(c->pes_bps);
    j["ts_kbps"] = kbps(c->ts_bps);
    j["peak_ts_kbps"] = kbps(c->peak_ts_bps);
    j["packets_per_s"] = round_to(c->packets_per_s, 3);
    j["pack_mode"] = in->pack_mode.empty() ? Json(nullptr) : Json(in->pack_mode);
    j["budget_broken"] = broken.empty() ? Json(nullptr) : Json(broken);
    print_json(j);
  } else {
    // Packed v4 carries several units in a PES: the count is of PES then.
    const char* what = in->pack_mode.empty() ? "units" : "PES";
    std::printf("stream: %s (%.3f frames/s, %llu %s incl. repeated headers)\n", path.c_str(), in->fps,
                static_cast<unsigned long long>(c->units), what);
    std::printf("payload      %10.1f kbit/s\n", c->payload_bps / 1000);
    std::printf("PES          %10.1f kbit/s  (+14 header bytes per %s)\n", c->pes_bps / 1000,
                in->pack_mode.empty() ? "unit" : "PES");
    std::printf("TS           %10.1f kbit/s  (%.1f packets/s, AF stuffing in the last packet)\n",
                c->ts_bps / 1000, c->packets_per_s);
    std::printf("TS peak 1 s  %10.1f kbit/s  (set the PID budget at least this high)\n",
                c->peak_ts_bps / 1000);
  }
  if (!broken.empty()) {
    if (args.verbosity() >= 0) std::fprintf(stderr, "signts bitrate: budget broken: %s\n", broken.c_str());
    return kExitCheckFailed;
  }
  return kExitOk;
}

const ts::Budget* budget_for(const std::vector<ts::Budget>& list, const ts::PidStats& p) {
  for (const ts::Budget& b : list)
    if (b.motion ? p.kind == ts::PidKind::Motion : b.pid == p.pid) return &b;
  return nullptr;
}

Json json_of(const ts::BitrateReport& r, const std::string& in, const std::vector<ts::Budget>& budgets,
             const std::vector<ts::Violation>& v) {
  Json j = json_report("bitrate");
  j["input"] = in;
  j["time_base"] = std::string(ts::to_string(r.time_base));
  j["pcr_pid"] = r.time_base == ts::TimeBase::Pcr ? Json(r.pcr_pid) : Json(nullptr);
  j["pcr_pid_reason"] = r.pcr_pid_reason;
  j["program"] = r.program;
  j["packets"] = r.packets;
  j["duration_s"] = round_to(r.duration_s, 6);
  j["ts_kbps"] = kbps(r.ts_bps);
  j["null_kbps"] = kbps(r.null_bps);
  j["null_share"] = round_to(r.null_share, 6);
  j["untimed_packets"] = r.untimed_packets;
  j["window_s"] = r.window_s;
  j["windows"] = r.windows;
  j["segments"] = r.segments;
  j["pcr_discontinuities"] = r.pcr_discontinuities;
  j["pcr_outliers"] = r.pcr_outliers;
  j["pcr_wraps"] = r.pcr_wraps;
  j["pcr_intervals"] = r.pcr_intervals;
  j["pcr_intervals_over_100ms"] = r.pcr_intervals_over_100ms;
  j["pcr_interval_max_s"] = round_to(r.pcr_interval_max_s, 6);
  j["warnings"] = Json(r.warnings);
  j["errors"] = Json{{"sync_losses", r.reader.sync_losses},
                     {"bytes_skipped", r.reader.bytes_skipped},
                     {"trailing_bytes", r.reader.trailing_bytes}};
  Json pids = Json::array();
  for (const ts::PidStats& p : r.pids) {
    Json e{{"pid", p.pid},
           {"kind", std::string(ts::to_string(p.kind))},
           {"program", p.program},
           {"packets", p.packets},
           {"share", round_to(p.share, 6)},
           {"kbps_avg", kbps(p.avg_bps)},
           {"kbps_min", kbps(p.min_bps)},
           {"kbps_max", kbps(p.max_bps)},
           {"cc_errors", p.cc_errors}};
    if (const ts::Budget* b = budget_for(budgets, p)) {
      e["budget_kbps"] = kbps(b->bps);
      e["budget_ok"] =
          std::none_of(v.begin(), v.end(), [&](const ts::Violation& x) { return x.pid == p.pid; });
    }
    pids.push_back(e);
  }
  j["pids"] = pids;
  Json viol = Json::array();
  for (const ts::Violation& x : v)
    viol.push_back(Json{{"pid", x.pid},
                        {"budget_kbps", kbps(x.budget_bps)},
                        {"measured_kbps", kbps(x.measured_bps)},
                        {"excess_kbps", kbps(x.measured_bps - x.budget_bps)},
                        {"average", x.average},
                        {"start_s", round_to(x.where.start_s, 6)},
                        {"end_s", round_to(x.where.end_s, 6)},
                        {"packet", x.where.first_packet},
                        {"windows_over", x.windows_over}});
  j["violations"] = viol;
  return j;
}

void print_table(const ts::BitrateReport& r, const std::string& in, const std::vector<ts::Budget>& budgets) {
  std::printf("file: %s\n", in.c_str());
  if (r.time_base == ts::TimeBase::Pcr)
    std::printf("time base: PCR of PID 0x%04X (%s), %llu segment(s), %llu wrap(s)\n", r.pcr_pid,
                r.pcr_pid_reason.c_str(), static_cast<unsigned long long>(r.segments),
                static_cast<unsigned long long>(r.pcr_wraps));
  else
    std::printf(
        "time base: ASSUMED constant TS rate (no usable PCR): rates are shares of that rate, no windows\n");
  std::printf("duration %.3f s   TS %.1f kbit/s   null %.1f kbit/s (%.2f %%)   packets %llu\n", r.duration_s,
              r.ts_bps / 1000, r.null_bps / 1000, r.null_share * 100,
              static_cast<unsigned long long>(r.packets));
  if (r.windows == 0 && r.time_base == ts::TimeBase::Pcr)
    std::printf("note: shorter than one %.3g s window: min and max are the average\n", r.window_s);
  else if (r.windows == 0)
    std::printf("note: no windows without a clock: min and max are the average\n");
  std::printf("  PID     kind          prog  packets    share  avg kbit/s  min kbit/s  max kbit/s  budget\n");
  for (const ts::PidStats& p : r.pids) {
    const ts::Budget* b = budget_for(budgets, p);
    std::printf("  0x%04X  %-12s %5u %8llu %7.2f %% %11.1f %11.1f %11.1f  %s\n", p.pid,
                std::string(ts::to_string(p.kind)).c_str(), p.program,
                static_cast<unsigned long long>(p.packets), p.share * 100, p.avg_bps / 1000, p.min_bps / 1000,
                p.max_bps / 1000, b ? (fmt_rate(b->bps)).c_str() : "");
  }
}

void print_violations(const std::vector<ts::Violation>& v) {
  for (const ts::Violation& x : v) {
    if (x.average)
      std::printf("BUDGET 0x%04X: average %.1f kbit/s over %.3f s is above %.1f kbit/s by %.1f kbit/s\n",
                  x.pid, x.measured_bps / 1000, x.where.end_s, x.budget_bps / 1000,
                  (x.measured_bps - x.budget_bps) / 1000);
    else
      std::printf(
          "BUDGET 0x%04X: %.1f kbit/s in the window %.3f-%.3f s (from packet %llu) is above %.1f kbit/s by "
          "%.1f kbit/s (%llu windows over)\n",
          x.pid, x.measured_bps / 1000, x.where.start_s, x.where.end_s,
          static_cast<unsigned long long>(x.where.first_packet), x.budget_bps / 1000,
          (x.measured_bps - x.budget_bps) / 1000, static_cast<unsigned long long>(x.windows_over));
  }
}

// Streams the tumbling windows to CSV and into the plot collector.
struct WindowOutputs {
  std::optional<core::AtomicFile> csv;
  std::optional<report::WindowCollector> plot;
  core::Result<void> status;
  void operator()(const ts::WindowSample& w) {
    if (plot) plot->add(w);
    if (!csv || !status) return;
    char line[128];
    std::snprintf(line, sizeof line, "%.6f,%.6f,%llu,ts,%.3f\n", w.span.start_s, w.span.end_s,
                  static_cast<unsigned long long>(w.span.first_packet), w.span.bps / 1000);
    std::string rows = line;
    for (const auto& [pid, bps] : w.pid_bps) {
      std::snprintf(line, sizeof line, "%.6f,%.6f,%llu,%u,%.3f\n", w.span.start_s, w.span.end_s,
                    static_cast<unsigned long long>(w.span.first_packet), pid, bps / 1000);
      rows += line;
    }
    status = csv->write(rows);
  }
};

core::Result<ts::BitrateConfig> config_from(const ArgParser& args) {
  ts::BitrateConfig cfg;
  auto bad = [](const std::string& m) { return core::Error(core::ErrorCode::InvalidArgument, m); };
  if (auto v = args.get("window")) {
    auto w = parse_double(*v);
    if (!w) return bad("--window needs seconds, like 1 or 0.5");
    cfg.window_s = *w;
  }
  if (auto v = args.get("program")) {
    auto p = parse_int(*v);
    if (!p || *p < 1 || *p > 0xFFFF) return bad("--program must be 1..65535");
    cfg.program = static_cast<std::uint16_t>(*p);
  }
  if (auto v = args.get("ts-rate")) {
    auto r = ts::parse_rate_text(*v);
    if (!r || *r <= 0) return bad("--ts-rate needs a rate like 15M");
    cfg.assumed_ts_bps = *r;
  }
  SIGNTS_ASSIGN_OR_RETURN(cfg.budgets, budgets_from(args));
  if (auto r = cfg.validate(); !r) return bad(r.error().detail);
  return cfg;
}

int write_plot(WindowOutputs& out, const ts::BitrateReport& r, const std::vector<ts::Budget>& budgets,
               const std::string& path, const std::string& in) {
  report::ChartOptions o;
  o.title = "Bitrate of " + std::filesystem::path(in).filename().string();
  if (auto w = write_chart_with_plugin(path, out.plot->series(r, budgets), o); !w)
    return fail("bitrate", w.error(), kExitOutput);
  return kExitOk;
}
}  // namespace

int cmd_bitrate(int argc, char** argv) {
  ArgParser args("bitrate", "IN.ts [options] | --stream STREAM.sgn|CLIP.baf",
                 "Per-PID bitrates on the PCR time base, budget checks, or the TS cost of a motion stream.");
  add_codec_options(args);
  add_ts_input_options(args);
  add_read_ahead_option(args);
  args.option("window", 'w', "SECONDS", "sliding window for min/max (default 1)")
      .option("program", 0, "N", "programme whose PCR PID is the time base (default: first in the PAT)")
      .option("budget", 'b', "PID=RATE", "budget, e.g. 0x101=200k or motion=64k (repeatable)", true)
      .option("budget-file", 0, "FILE", "budgets, one PID=RATE per line, '#' comments")
      .flag("average", 0, "judge budgets on the average instead of every window")
      .option("ts-rate", 0, "RATE", "without PCR: assume this constant TS rate (labelled as assumed)")
      .option("csv", 0, "FILE", "write the windows as CSV (start_s,end_s,first_packet,pid,kbps)")
      .option("plot", 0, "FILE.png|.svg",
              "chart of each PID's bitrate over time: average, peak window, budget")
      .option("stream", 0, "FILE", "predict the TS cost of a motion stream (.sgn, or BAF with --codec)")
      .option("pack-ms", 0, "MS",
              "with --stream, v4: the packing delay of the mux (default 120, 0: a PES a unit)")
      .option("pack-mode", 0, "MODE",
              "with --stream, v4: split (default) or whole, as signts mux --pack-mode")
      .flag("live", 0, "with --stream, v4: cut the PES as the live mux does, as the units arrive")
      .flag("json", 0, "print a JSON report on stdout")
      .epilog(
          "Exit codes: 0 all budgets held, 1 a budget was broken, 2 usage, 3 bad input, 4 output error.\n"
          "Example:\n  signts bitrate in.ts --budget motion=100k --plot rates.png");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  std::string read_ahead;
  if (const std::string e = read_ahead_mode(args, read_ahead); !e.empty())
    return fail("bitrate", e, kExitUsage);
  if (auto s = args.get("stream")) return predict(args, *s);
  for (const char* o : {"live", "pack-ms", "pack-mode"})
    if (args.has(o)) return fail("bitrate", std::string("--") + o + " goes with --stream", kExitUsage);
  if (args.positionals().size() != 1)
    return fail("bitrate", "give exactly one input TS (or --stream FILE)", kExitUsage);
  const std::string in = args.positionals()[0];
  auto cfg = config_from(args);
  if (!cfg)
    return fail("bitrate", cfg.error(),
                cfg.error().code == core::ErrorCode::Syntax ? kExitUsage : kExitUsage);
  WindowOutputs out;
  for (const char* name : {"csv", "plot"})
    if (auto o = args.get(name))
      if (auto r = core::check_output_is_not_input(*o, in, std::string("--") + name); !r)
        return fail("bitrate", r.error(), kExitUsage);
  if (auto c = args.get("csv")) {
    auto f = core::AtomicFile::create(*c);
    if (!f) return fail("bitrate", f.error(), kExitOutput);
    out.csv.emplace(std::move(*f));
    out.status = out.csv->write(std::string("start_s,end_s,first_packet,pid,kbps\n"));
  }
  if (auto p = args.get("plot")) {
    if (auto f = report::chart_format_for(*p); !f) return fail("bitrate", f.error(), kExitUsage);
    out.plot.emplace();
  }
  auto src = open_ts_input(in, args);
  if (!src) return fail("bitrate", src.error().in_file(in), ts_io_exit_code(src.error(), kExitBadInput));
  enable_read_ahead(*src, read_ahead);
  auto reader = ts::PacketReader::open(*src->source);
  if (!reader) return fail("bitrate", src->explain(reader.error()), kExitBadInput);
  auto rep = ts::analyze_bitrate(*reader, *cfg, [&out](const ts::WindowSample& w) { out(w); });
  if (!rep) return fail("bitrate", rep.error().in_file(in), kExitBadInput);
  if (rep->time_base == ts::TimeBase::None)
    return fail("bitrate",
                in + ": no usable PCR, so there is no time base for a bitrate; --ts-rate RATE assumes one",
                kExitBadInput);
  if (!out.status) return fail("bitrate", out.status.error(), kExitOutput);
  if (out.csv)
    if (auto r = out.csv->commit(); !r) return fail("bitrate", r.error(), kExitOutput);
  if (auto p = args.get("plot"))
    if (int rc = write_plot(out, *rep, cfg->budgets, *p, in); rc != kExitOk) return rc;
  const auto violations = ts::check(*rep, ts::Limits{cfg->budgets, args.has("average")});
  // A budget that checks nothing (a mistyped PID, no motion PID) is said: it
  // read as "every budget held" (stderr and the JSON's warnings).
  for (const ts::Budget& b : cfg->budgets) {
    if (b.motion) {
      if (std::none_of(rep->pids.begin(), rep->pids.end(),
                       [](const ts::PidStats& p) { return p.kind == ts::PidKind::Motion; }))
        rep->warnings.push_back("--budget motion: no motion PID ('SGNT' registration) in the stream");
    } else if (rep->find(b.pid) == nullptr) {
      char line[96];
      std::snprintf(line, sizeof line,
                    "--budget 0x%04X: no packet of PID 0x%04X in the stream: nothing checked", b.pid, b.pid);
      rep->warnings.emplace_back(line);
    }
  }
  // The reader's notes (junk skipped, a cut last packet) first, as info and
  // demux give them: stderr and the JSON's warnings hold the same lines.
  {
    std::vector<std::string> all = reader_notes(rep->reader, "not counted");
    all.insert(all.end(), rep->warnings.begin(), rep->warnings.end());
    rep->warnings = std::move(all);
  }
  if (args.verbosity() >= 0)
    for (const std::string& w : rep->warnings) warn("bitrate", in + ": " + w);
  src->report("bitrate", args.verbosity());
  for (std::string& w : src->warnings()) rep->warnings.push_back(std::move(w));  // a udp:// input's
  if (args.has("json")) {
    Json j = json_of(*rep, in, cfg->budgets, violations);
    j["udp_input"] = src->json();
    print_json(j);
  } else {
    print_table(*rep, in, cfg->budgets);
    print_violations(violations);
  }
  return violations.empty() ? kExitOk : kExitCheckFailed;
}

}  // namespace signts::tools
