"""`uavsim`: the one command line of the simulator.

uavsim run SCENARIO.yaml     run a scenario: processes, clock, record, score, plots
uavsim validate SCENARIO     check a scenario file without running it
uavsim validate --fields     every field of the scenario format, from the schema
uavsim list                  the scenario library
uavsim agent ...             one UAV agent process (what `run` starts)
uavsim traffic ...           the traffic generator process (what `run` starts)
uavsim adsb encode|decode    encode DF17 frames / decode frames with pyModeS
uavsim compare SCENARIO...   resolution methods side by side (in process, a pool)
uavsim campaign SPEC --out D safety campaigns: families x methods x channels, with CIs
uavsim generate FAMILY ...   seeded encounter cases (pairwise, super) as scenario files
uavsim channel               the 1090 MHz capacity study: decode and update probabilities vs UAVs
uavsim filters               the paper's section 5.1 filter comparison
uavsim feed|ingest|replay    ADS-B tool bridges: Beast/AVR/SBS feeds, ingest, replay
uavsim bench                 every benchmark, quick, one table of figures and targets
uavsim report DIR            the HTML page of a run (rebuilt) or of a campaign
uavsim animate RUN_DIR --out run.gif|mp4   the replay as a GIF or MP4 for slides
uavsim export bluesky SCEN   a scenario as a BlueSky .scn file (stdout)
uavsim import bluesky F.scn  a BlueSky .scn file as a scenario (stdout)
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from broadcaster import cli_adsb
from scenarios import feeds_cli, live_view

__all__ = ["build_parser", "main"]


def _cmd_run(args: argparse.Namespace) -> int:
    from scenarios.runner import RunOptions, run_scenario
    from scenarios.schema import ScenarioError, find_scenario, load_scenario

    path = find_scenario(args.scenario)
    try:
        scenario = load_scenario(path, seed=args.seed)
    except ScenarioError as exc:
        print(exc, file=sys.stderr)
        return 2
    overrides = {}
    if args.clock:
        overrides["clock"] = args.clock
    if args.time_scale is not None:
        if not args.time_scale > 0:
            print(f"uavsim run: --time-scale: {args.time_scale} must be > 0", file=sys.stderr)
            return 2
        overrides["time_scale"] = args.time_scale
    if args.duration_s is not None:
        if not args.duration_s > 0:
            print(f"uavsim run: --duration-s: {args.duration_s} must be > 0", file=sys.stderr)
            return 2
        overrides["duration_s"] = args.duration_s
    if overrides:
        import dataclasses

        scenario = dataclasses.replace(scenario, **overrides)
    out_dir = (
        Path(args.out)
        if args.out
        else Path("runs") / f"{scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}"
    )
    # --- --out must be writable before the run starts (scenarios.out_dir) ---
    from scenarios.out_dir import out_dir_problem

    problem = out_dir_problem(out_dir)
    if problem:
        print(f"uavsim run: --out: {problem}", file=sys.stderr)
        return 2
    # --- --run-id / --feed (scenarios.feeds_cli) ---
    try:
        hooks = feeds_cli.RunHooks(args)
    except ValueError as exc:
        print(f"uavsim run: {exc}", file=sys.stderr)
        return 2
    # --- --view (scenarios.live_view) ---
    from scenarios.live_view import ViewError, ViewHooks
    from scenarios.schema import scenario_to_dict

    try:
        view = ViewHooks(args, scenario_to_dict(scenario), out_dir)
    except ViewError as exc:
        hooks.close()
        print(f"uavsim run: {exc}", file=sys.stderr)
        return 2
    # --- end --view ---
    try:
        result = run_scenario(
            scenario,
            RunOptions(
                out_dir=out_dir,
                progress=not args.quiet,
                fail_on_los=args.fail_on_los,
                run_id=hooks.run_id,
                on_ready=hooks.on_ready,
                on_progress=view.on_progress,
            ),
        )
    finally:
        hooks.close()
    # --- end --run-id / --feed ---
    view.finish(out_dir / "report.html")
    # --- a full disk mid-run (exit 4), an overloaded real-time run (scenarios.runner) ---
    if result.overload is not None:
        print(f"uavsim run: warning: {result.overload}", file=sys.stderr)
    if result.output_error is not None:
        print(f"uavsim run: --out: {result.output_error}", file=sys.stderr)
    return result.exit_code


def _cmd_validate(args: argparse.Namespace) -> int:
    from scenarios.schema import scenario_field_docs, validate_main

    if args.fields:
        print("\n".join(scenario_field_docs()))
        if not args.scenarios:
            return 0
    if not args.scenarios:
        print(
            "uavsim validate: give scenario files or library names (or --fields)", file=sys.stderr
        )
        return 2
    return max(validate_main(p) for p in args.scenarios)


def _cmd_list(args: argparse.Namespace) -> int:
    from scenarios.schema import ScenarioError, library_scenarios, load_scenario

    for name, path in library_scenarios().items():
        try:
            s = load_scenario(path)
            first = (s.description.strip().splitlines() or [""])[0]
            print(f"{name:24s} {len(s.uavs):3d} uavs {len(s.intruders):3d} intruders  {first}")
        except ScenarioError as exc:
            print(f"{name:24s} INVALID: {exc}")
    return 0


def _cmd_agent(args: argparse.Namespace) -> int:
    if "--config" in args.rest and "--config-json" not in args.rest:
        # A deployed agent: one YAML file says everything (scenarios.deploy).
        deploy_parser = argparse.ArgumentParser(
            prog="uavsim agent --config", description="Run one UAV from an agent file."
        )
        deploy_parser.add_argument("--config", required=True, help="the agent YAML file")
        deploy_parser.add_argument("--log-level", default="WARNING")
        deploy_args = deploy_parser.parse_args(args.rest)
        from scenarios.deploy import main as deploy_main

        return deploy_main(deploy_args.config, log_level=deploy_args.log_level)
    from uav_agent.process import main as agent_main

    return agent_main(args.rest)


def _cmd_router(args: argparse.Namespace) -> int:
    from broadcaster.bus.router import main as router_main

    return router_main(args.rest)


def _cmd_traffic(args: argparse.Namespace) -> int:
    from traffic_gen.process import main as traffic_main

    return traffic_main(args.rest)


def _cmd_filters(args: argparse.Namespace) -> int:
    from scenarios.experiments.filters import main as filters_main

    return filters_main(args.rest)


def _cmd_compare(args: argparse.Namespace) -> int:
    from scenarios.compare import main as compare_main

    return compare_main(args.rest)


def _cmd_generate(args: argparse.Namespace) -> int:
    from scenarios.generate_cli import main as generate_main

    return generate_main(args.rest)


def _cmd_campaign(args: argparse.Namespace) -> int:
    from scenarios.campaign.cli import main as campaign_main

    return campaign_main(args.rest)


def _cmd_channel(args: argparse.Namespace) -> int:
    from scenarios.channel_cli import main as channel_main

    return channel_main(args.rest)


def _cmd_bench(args: argparse.Namespace) -> int:
    from scenarios.bench_cli import main as bench_main

    return bench_main(args.rest)


def _cmd_report(args: argparse.Namespace) -> int:
    from scenarios.report_cli import main as report_main

    return report_main(args.rest)


def _cmd_animate(args: argparse.Namespace) -> int:
    from scenarios.animate import main as animate_main

    return animate_main(args.rest)


def _cmd_export(args: argparse.Namespace) -> int:
    from scenarios.bluesky_cli import export_main

    return export_main(args.rest)


def _cmd_import(args: argparse.Namespace) -> int:
    from scenarios.bluesky_cli import import_main

    return import_main(args.rest)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uavsim",
        description=(
            "Zenoh-distributed multi-UAV simulator for ADS-B-based collision avoidance: "
            "every UAV is its own process, hears the others only through real DF17 "
            "squitters, tracks them with a UKF and resolves velocity-obstacle conflicts."
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Run `uavsim COMMAND --help` for the options of each command.",
    )
    sub = parser.add_subparsers(title="commands", metavar="COMMAND")

    run = sub.add_parser(
        "run",
        help="run a scenario (processes, clock, record, score, plots)",
        description=(
            "Validate SCENARIO, start one process per UAV plus the traffic generator, run "
            "the clock, record everything, score the run and write summary.json, "
            "trajectories.csv, events.jsonl, adsb.log, PNG plots and report.html (the page to "
            "watch the run: `uavsim report` rebuilds it) into the output folder. "
            "Exit codes: 0 completed, 1 LoS with --fail-on-los, 2 invalid input, 3 a process "
            "died, froze or stalled (results are still written), 4 the output folder filled "
            "up or failed during the run (the run is stopped; what was written is kept)."
        ),
    )
    run.add_argument("scenario", help="a scenario YAML file, or the name of a library scenario")
    run.add_argument(
        "--out", metavar="DIR", help="output folder (default runs/<name>-<timestamp>/)"
    )
    run.add_argument("--seed", type=int, help="override the scenario's seed")
    run.add_argument(
        "--clock", choices=("lockstep", "realtime"), help="override the scenario's clock"
    )
    run.add_argument(
        "--time-scale", type=float, help="simulated seconds per wall second (realtime)"
    )
    run.add_argument("--duration-s", type=float, help="override the scenario's duration")
    run.add_argument(
        "--fail-on-los", action="store_true", help="exit 1 if any pair lost separation"
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    feeds_cli.add_run_arguments(run)  # --run-id, --feed and the feed options
    live_view.add_run_arguments(run)  # --view, --view-port, --view-linger-s
    run.set_defaults(func=_cmd_run)

    validate = sub.add_parser("validate", help="check scenario files without running them")
    validate.add_argument("scenarios", nargs="*", help="scenario YAML files or library names")
    validate.add_argument(
        "--fields",
        action="store_true",
        help="list every field of the scenario format (type, bounds, default, unit)",
    )
    validate.set_defaults(func=_cmd_validate)

    lst = sub.add_parser("list", help="list the scenario library")
    lst.set_defaults(func=_cmd_list)

    for name, func, text in (
        (
            "agent",
            _cmd_agent,
            "run one UAV: `--config agent.yaml` on a companion computer, or as `run` starts it",
        ),
        ("router", _cmd_router, "host a Zenoh router for a fleet (TLS and access control)"),
        ("traffic", _cmd_traffic, "run the traffic generator process"),
        ("compare", _cmd_compare, "fly scenarios with several resolution methods, side by side"),
        ("campaign", _cmd_campaign, "thousands of seeded encounters per method, scored with CIs"),
        ("generate", _cmd_generate, "seeded cases (pairwise, super, traffic) as scenario files"),
        ("filters", _cmd_filters, "the paper's section 5.1 UKF/EKF/KF comparison"),
        ("channel", _cmd_channel, "1090 MHz capacity: decode/update probability vs UAVs in range"),
        ("bench", _cmd_bench, "run every benchmark (quick) and print figures beside targets"),
        ("report", _cmd_report, "write the HTML page of a run directory or a campaign directory"),
        ("animate", _cmd_animate, "render a run's replay as a GIF or MP4 (matplotlib)"),
        ("export", _cmd_export, "write a scenario as a BlueSky scenario file (export bluesky)"),
        ("import", _cmd_import, "read a BlueSky scenario file as a scenario (import bluesky)"),
    ):
        p = sub.add_parser(name, help=text, add_help=False)
        p.add_argument("rest", nargs=argparse.REMAINDER)
        p.set_defaults(func=func)

    cli_adsb.register(sub)
    feeds_cli.register(sub)
    return parser


_PASSTHROUGH = {
    "agent": _cmd_agent,
    "traffic": _cmd_traffic,
    "filters": _cmd_filters,
    "compare": _cmd_compare,
    "campaign": _cmd_campaign,
    "generate": _cmd_generate,
    "router": _cmd_router,
    "bench": _cmd_bench,
    "channel": _cmd_channel,
    "report": _cmd_report,
    "animate": _cmd_animate,
    "export": _cmd_export,
    "import": _cmd_import,
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in _PASSTHROUGH:
        # These commands own their whole argument list (and their --help).
        return int(_PASSTHROUGH[argv[0]](argparse.Namespace(rest=argv[1:])))
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
