//! `arrc-sim`: run the paper's experiments and single scenarios from the command line.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use arrc_sim::mcap_log::{Compression, Precision, WriteOptions};
use arrc_sim::{
    apply_override, format_table, paper_experiments, run_with, ControllerKind, LogOptions, LogSink,
    Profile, Recording, RunOptions, RunResult, Scenario, SimError, XyControllers, XyScenario,
};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

/// Simulator of the linear-motor stage of Xu & Yao, "On the design of adaptive robust
/// repetitive controllers", with the paper's controllers.
#[derive(Parser)]
#[command(name = "arrc-sim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How logs are written.
#[derive(Args, Clone)]
struct LogArgs {
    /// Chunk compression of the MCAP log.
    #[arg(long, value_enum, default_value_t = Compression::default())]
    compression: Compression,
    /// Precision of the logged values.
    #[arg(long = "log-precision", value_enum, default_value_t = Precision::F64)]
    precision: Precision,
    /// Log every N-th sample (1: every sample).
    #[arg(long = "log-every", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario with one controller and print its metrics per period.
    Run {
        /// A preset name (see `arrc-sim scenarios`) or a TOML file.
        #[arg(long)]
        scenario: String,
        /// The controller.
        #[arg(long, value_enum)]
        controller: ControllerKind,
        /// Noise seed (replaces the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        /// Duration in seconds (replaces the scenario's).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Write the run to this MCAP file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario or controller parameter: KEY=VALUE (TOML value), repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Unmodelled parts: `ideal` (the preset as is) or `paper` (calibrated noise and cogging).
        #[arg(long, value_enum, default_value_t = Profile::Ideal)]
        profile: Profile,
        /// X-Y scenarios: add Koren's cross-coupling to the axes' controllers (with `--controller
        /// pid`: the cross-coupled PD).
        #[arg(long = "cross-coupled")]
        cross_coupled: bool,
        #[command(flatten)]
        log: LogArgs,
    },
    /// Run the `circle` X-Y preset with PD, cross-coupled PD, ARC, ARRC and arrc-q, and print
    /// the max contour error and the largest reversal spike of each revolution (the README's
    /// table).
    Contouring {
        /// Number of revolutions.
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=1000))]
        revolutions: u64,
    },
    /// Run every experiment of the paper, print one table and write one MCAP per run.
    Paper {
        /// Folder for the MCAP logs.
        #[arg(long, default_value = "out/paper")]
        out_dir: PathBuf,
        /// Unmodelled parts: `paper` (calibrated noise and cogging, default) or `ideal`.
        #[arg(long, value_enum, default_value_t = Profile::Paper)]
        profile: Profile,
        #[command(flatten)]
        log: LogArgs,
    },
    /// Run a sweep spec (a grid of parameters times seeds) in parallel and write one CSV row
    /// per run: the run's index, grid values and seed, and its metrics.
    Sweep {
        /// The sweep spec (TOML; see the `arrc_sim::sweep` docs or docs/sweeps.md).
        spec: PathBuf,
        /// Runs at a time (default: one per core). The table does not depend on it.
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
        jobs: Option<u64>,
        /// Write the table to this CSV file (default: standard output).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write one MCAP log per run into this folder (`run-0000.mcap`, ... in grid order).
        #[arg(long)]
        logs: Option<PathBuf>,
        #[command(flatten)]
        log: LogArgs,
    },
    /// Design from the bounds: the constants of (47) for the scenario's stage, the smallest
    /// gains of (50), the bound h of (49) and the verdict on the scenario's own gains.
    Design {
        /// A preset name (see `arrc-sim scenarios`) or a TOML file.
        #[arg(long)]
        scenario: String,
        /// The controller whose law (49) is checked.
        #[arg(long, value_enum, default_value_t = ControllerKind::Arc)]
        controller: ControllerKind,
        /// The l1 of the minimal gains (default: the scenario's).
        #[arg(long)]
        l1: Option<f64>,
        /// Largest payload in kg: the mass range's upper end (default: the scenario's payload).
        #[arg(long = "payload-max-kg")]
        payload_max_kg: Option<f64>,
        /// A stage parameter's range, NAME=LO..HI (repeatable): the design holds for every
        /// plant inside (names: docs/design.md § Parameter ranges).
        #[arg(long = "range", value_name = "NAME=LO..HI")]
        range: Vec<arrc_sim::design::ParamRange>,
        /// Also the verdict at each of these largest payloads, kg (comma-separated).
        #[arg(long = "payload-sweep", value_delimiter = ',')]
        payload_sweep: Vec<f64>,
        /// Override a scenario or controller parameter before the check: KEY=VALUE, repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Also run the scenario with its own gains and with the minimal gains (rounded up to
        /// 4 significant digits) and print their metrics.
        #[arg(long)]
        run: bool,
        /// Print the report as JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// List the preset scenarios.
    Scenarios,
}

/// clap's error as one line (`invalid value 'lqr' for '--controller <CONTROLLER>' [possible
/// values: arc, arrc, dtrc, pid]`), without its "For more information" hint.
fn clap_one_line(e: &clap::Error) -> String {
    let text = e.to_string();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("For more information"))
        .collect();
    let line = arrc_sim::one_line(&kept.join(" "));
    line.strip_prefix("error: ").unwrap_or(&line).to_string()
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help, --version: clap's own output, exit 0.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("arrc-sim: error: {}", clap_one_line(&e));
            return ExitCode::from(2);
        }
    };
    install_signal_cleanup();
    let result = match cli.command {
        Command::Run {
            scenario,
            controller,
            seed,
            duration,
            out,
            set,
            profile,
            cross_coupled,
            log,
        } if is_xy(&scenario) => cmd_run_xy(
            &scenario,
            XyControllers {
                cross_coupled,
                ..XyControllers::both(controller)
            },
            RunOptions {
                seed,
                duration_s: duration,
            },
            &set,
            profile,
            out.as_deref(),
            &log,
        ),
        Command::Run {
            scenario,
            controller,
            seed,
            duration,
            out,
            set,
            profile,
            cross_coupled,
            log,
        } => {
            if cross_coupled {
                Err(SimError::Inconsistent {
                    field: "--cross-coupled".into(),
                    reason: "only for X-Y scenarios (circle, figure8, a file with [contour])"
                        .into(),
                })
            } else {
                cmd_run(
                    &scenario,
                    controller,
                    RunOptions {
                        seed,
                        duration_s: duration,
                    },
                    out.as_deref(),
                    &set,
                    profile,
                    &log,
                )
            }
        }
        Command::Contouring { revolutions } => {
            arrc_sim::contouring_table(revolutions as usize).and_then(|t| emit(&t))
        }
        Command::Paper {
            out_dir,
            profile,
            log,
        } => cmd_paper(&out_dir, profile, &log),
        Command::Sweep {
            spec,
            jobs,
            out,
            logs,
            log,
        } => cmd_sweep(&spec, jobs, out.as_deref(), logs, &log),
        Command::Design {
            scenario,
            controller,
            l1,
            payload_max_kg,
            range,
            payload_sweep,
            set,
            run,
            json,
        } => cmd_design(
            &scenario,
            &arrc_sim::design::DesignOptions {
                controller,
                l1,
                payload_max_kg,
                ranges: range,
            },
            &payload_sweep,
            &set,
            run,
            json,
        ),
        Command::Scenarios => cmd_scenarios(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("arrc-sim: error: {}", arrc_sim::one_line(&e.to_string()));
            ExitCode::FAILURE
        }
    }
}

/// On SIGINT, SIGTERM or SIGHUP: removes the temporaries of the logs and tables being written
/// (their targets keep their previous content) and exits with 128 + the signal's number.
fn install_signal_cleanup() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            let removed = arrc_sim::mcap_log::remove_temporaries();
            eprintln!(
                "arrc-sim: stopped by signal {sig}; {removed} unfinished file(s) removed, \
                 the targets are as they were"
            );
            std::process::exit(128 + sig);
        }
    });
}

/// Writes to stdout, control characters escaped ([`arrc_sim::printable`]); a closed pipe
/// (`arrc-sim run ... | head`) becomes an error, not a panic.
fn emit(text: &str) -> Result<(), SimError> {
    use std::io::Write;
    let text = arrc_sim::printable(text);
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|()| o.flush())
        .map_err(|source| SimError::Io {
            action: "cannot write to standard output",
            path: PathBuf::from("-"),
            source,
        })
}

/// `println!` through [`emit`], returning its error from the enclosing function.
macro_rules! out {
    ($($arg:tt)*) => {
        emit(&format!("{}\n", format_args!($($arg)*)))?
    };
}

fn cmd_scenarios() -> Result<(), SimError> {
    for name in Scenario::preset_names() {
        match Scenario::preset(name) {
            Ok(s) => out!("{name:<17} {}", s.description),
            Err(e) => out!("{name:<17} ({e})"),
        }
    }
    for name in XyScenario::preset_names() {
        match XyScenario::preset(name) {
            Ok(s) => out!("{name:<17} {}", s.description),
            Err(e) => out!("{name:<17} ({e})"),
        }
    }
    Ok(())
}

/// A preset name, or else a TOML file (and its path, which a log must never replace).
fn load_scenario(name: &str) -> Result<(Scenario, Option<PathBuf>), SimError> {
    if Scenario::preset_names().contains(&name) {
        return Ok((Scenario::preset(name)?, None));
    }
    if Path::new(name).exists() || name.ends_with(".toml") {
        return Ok((Scenario::from_file(name)?, Some(PathBuf::from(name))));
    }
    Ok((Scenario::preset(name)?, None))
}

fn parse_set(item: &str) -> Result<(String, toml::Value), SimError> {
    let bad = |reason: String| SimError::Inconsistent {
        field: "--set".into(),
        reason,
    };
    if item.chars().any(char::is_control) {
        return Err(bad(format!(
            "`{}` has a control character (a line break?); one KEY=VALUE per --set",
            arrc_sim::one_line(item)
        )));
    }
    let (k, v) = item
        .split_once('=')
        .ok_or_else(|| bad(format!("`{}` is not KEY=VALUE", arrc_sim::one_line(item))))?;
    let doc = format!("v = {v}");
    // Exactly one value: a document with more keys than `v` is not one TOML value.
    let value = doc
        .parse::<toml::Table>()
        .ok()
        .filter(|t| t.len() == 1)
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(v.to_string()));
    Ok((k.trim().to_string(), value))
}

fn progress_bar(total: u64, label: &str) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = ProgressBar::new(total);
    if let Ok(style) = ProgressStyle::with_template("{msg:24} [{bar:40}] {pos}/{len} samples") {
        pb.set_style(style);
    }
    pb.set_message(arrc_sim::printable(label));
    Some(pb)
}

fn log_options(log: &LogArgs, protect: Option<PathBuf>) -> LogOptions {
    LogOptions {
        every: log.every,
        write: WriteOptions {
            compression: log.compression,
            precision: log.precision,
            protect: protect.into_iter().collect(),
            ..WriteOptions::default()
        },
    }
}

/// Runs with a progress bar, streaming to `log` if given; keeps no trace. The run's result
/// comes back even when its log failed, with the log's error beside it.
fn run_logged(
    scenario: &Scenario,
    kind: ControllerKind,
    label: &str,
    log: Option<LogSink>,
) -> Result<(RunResult, Option<Result<PathBuf, SimError>>), SimError> {
    let pb = progress_bar(scenario.samples(), label);
    let mut tick = |done: u64, _total: u64| {
        if let Some(pb) = &pb {
            pb.set_position(done);
        }
        true
    };
    let mut log = log;
    let mut recording = Recording {
        trace_every: None,
        sinks: Vec::new(),
        progress: Some(&mut tick),
    };
    if let Some(l) = log.as_mut() {
        recording.sinks.push(l);
    }
    let result = run_with(scenario, kind, &RunOptions::default(), recording)?;
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    Ok((result, log.map(LogSink::finish)))
}

fn cmd_run(
    name: &str,
    kind: ControllerKind,
    options: RunOptions,
    out: Option<&Path>,
    set: &[String],
    profile: Profile,
    log: &LogArgs,
) -> Result<(), SimError> {
    let (scenario, origin) = load_scenario(name)?;
    let mut scenario = profile.apply(scenario);
    for item in set {
        let (k, v) = parse_set(item)?;
        apply_override(&mut scenario, kind, &k, v)?;
    }
    let scenario = arrc_sim::prepare(&scenario, &options)?;
    let sink = out.map(|p| LogSink::new(p, log_options(log, origin)));
    let (result, logged) = run_logged(
        &scenario,
        kind,
        &format!("{} {}", scenario.name, kind),
        sink,
    )?;
    let m = &result.metrics;
    out!(
        "scenario {} | controller {} | seed {} | {} samples | held {} | saturated {} | rejected {}",
        scenario.name,
        kind,
        scenario.seed,
        result.samples,
        result.held,
        result.saturated,
        result.rejected
    );
    if !scenario.faults.is_empty() {
        let counts: Vec<String> = arrc_sim::FaultKind::ALL
            .iter()
            .map(|&k| format!("{} {}", k.name(), result.faults.get(k)))
            .collect();
        out!("faults (samples affected): {}", counts.join(", "));
    }
    out!(
        "{:>6} {:>10} {:>13} {:>12} {:>17}",
        "period",
        "start s",
        "max|e1| um",
        "rms e1 um",
        "rms du mV (chat.)"
    );
    for p in &m.per_period {
        out!(
            "{:>6} {:>10.3} {:>13.3} {:>12.3} {:>17.4}{}",
            p.index,
            p.start_time,
            p.max_abs_e1 * 1e6,
            p.rms_e1 * 1e6,
            p.rms_du * 1e3,
            if p.complete { "" } else { "  (partial)" }
        );
    }
    let start = m.per_period.first().map_or(0.0, |p| p.start_time);
    let conv = if !m.per_period.iter().any(|p| p.complete) {
        "n/a (no complete period: the run is shorter than one period)".to_string()
    } else if !m.converged {
        "n/c (not converged: the last period's error is over 1.5x the first's)".to_string()
    } else if m.convergence_time <= start {
        // The rule found no sample above twice the final error: nothing to converge from
        // (a constant error, a stuck sensor), which is not a convergence at t = 0.
        format!(
            "none needed (|e1| never above twice the final {:.3} um)",
            m.final_error * 1e6
        )
    } else {
        format!("{:.4} s", m.convergence_time)
    };
    out!(
        "transient {:.3} um | final {:.3} um | convergence {} | chattering {:.4} mV",
        m.transient * 1e6,
        m.final_error * 1e6,
        conv,
        m.chattering * 1e3
    );
    match logged {
        Some(Ok(p)) => out!("log: {}", p.display()),
        Some(Err(e)) => return Err(e),
        None => {}
    }
    Ok(())
}

/// Whether `name` is an X-Y preset or a TOML file with a `[contour]` table.
fn is_xy(name: &str) -> bool {
    XyScenario::preset_names().contains(&name)
        || (!Scenario::preset_names().contains(&name)
            && XyScenario::is_xy_file(std::path::Path::new(name)))
}

/// `arrc-sim run` on an X-Y scenario: the per-revolution contour table and each axis's
/// metrics, the run streamed to the MCAP log `out` if given. `set` are X-Y overrides
/// (`x.plant.mass=0.1`, `contour.radius=0.02`).
fn cmd_run_xy(
    name: &str,
    controllers: XyControllers,
    options: RunOptions,
    set: &[String],
    profile: Profile,
    out: Option<&Path>,
    log: &LogArgs,
) -> Result<(), SimError> {
    if profile != Profile::Ideal {
        return Err(SimError::Inconsistent {
            field: "--profile".into(),
            reason: "X-Y scenarios run the ideal profile only".into(),
        });
    }
    let (mut scenario, origin) = if XyScenario::preset_names().contains(&name) {
        (XyScenario::preset(name)?, None)
    } else {
        (XyScenario::from_file(name)?, Some(PathBuf::from(name)))
    };
    for item in set {
        let (k, v) = parse_set(item)?;
        arrc_sim::apply_xy_override(&mut scenario, [controllers.x, controllers.y], &k, v)?;
    }
    let mut sink = out.map(|p| arrc_sim::XyLogSink::new(p, log_options(log, origin)));
    let pb = progress_bar(
        scenario.samples(),
        &format!("{} {controllers}", scenario.name),
    );
    let mut tick = |done: u64, _total: u64| {
        if let Some(pb) = &pb {
            pb.set_position(done);
        }
        true
    };
    let r = arrc_sim::run_xy(
        &scenario,
        controllers,
        &options,
        arrc_sim::XyRecording {
            trace_every: None,
            sinks: sink
                .iter_mut()
                .map(|s| s as &mut dyn arrc_sim::XySink)
                .collect(),
            progress: Some(&mut tick),
        },
    )?;
    let logged = sink.map(arrc_sim::XyLogSink::finish);
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    out!(
        "scenario {} | controllers {} | seed {} | {} samples | X held {} saturated {} | Y held {} \
         saturated {}",
        r.scenario.name,
        r.controllers,
        r.scenario.seed,
        r.samples,
        r.x.counts.held,
        r.x.counts.saturated,
        r.y.counts.held,
        r.y.counts.saturated
    );
    let circle = r.scenario.contour.circle().is_some();
    let mut head = format!(
        "{:>4} {:>9} {:>10} {:>10} {:>9} {:>9}",
        "rev", "start s", "max|eps| um", "rms eps um", "max|ex| um", "max|ey| um"
    );
    if circle {
        head.push_str(&format!(
            " {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
            "circ. um", "rad+ um", "rad- um", "0deg um", "90deg um", "180deg", "270deg"
        ));
    }
    out!("{head}");
    for p in &r.contour.per_revolution {
        let mut line = format!(
            "{:>4} {:>9.3} {:>10.3} {:>10.3} {:>9.3} {:>9.3}",
            p.index,
            p.start_time,
            p.max_contour_error * 1e6,
            p.rms_contour_error * 1e6,
            p.max_e_x * 1e6,
            p.max_e_y * 1e6
        );
        if let Some(c) = &p.circle {
            line.push_str(&format!(
                " {:>9.3} {:>8.3} {:>8.3} {:>+8.3} {:>+8.3} {:>+8.3} {:>+8.3}",
                c.circular_deviation * 1e6,
                c.radial_max * 1e6,
                c.radial_min * 1e6,
                c.reversal_spikes[0] * 1e6,
                c.reversal_spikes[1] * 1e6,
                c.reversal_spikes[2] * 1e6,
                c.reversal_spikes[3] * 1e6
            ));
        }
        if !p.complete {
            line.push_str("  (partial)");
        }
        out!("{line}");
    }
    for (axis, a) in [("X", &r.x), ("Y", &r.y)] {
        out!(
            "{axis} axis ({}): transient {:.3} um | final {:.3} um | chattering {:.4} mV",
            a.settings.kind(),
            a.metrics.transient * 1e6,
            a.metrics.final_error * 1e6,
            a.metrics.chattering * 1e3
        );
    }
    match logged {
        Some(Ok(p)) => out!("log: {}", p.display()),
        Some(Err(e)) => return Err(e),
        None => {}
    }
    Ok(())
}

/// `x` rounded up to 4 significant digits (a minimal gain that still satisfies (50)).
fn round_up(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(3 - x.log10().floor() as i32);
    (x * scale).ceil() / scale
}

fn cmd_design(
    name: &str,
    options: &arrc_sim::design::DesignOptions,
    payloads: &[f64],
    set: &[String],
    run: bool,
    json: bool,
) -> Result<(), SimError> {
    use arrc_sim::design::{design, format_design, format_payload_sweep, payload_sweep};
    let (mut scenario, _) = load_scenario(name)?;
    let kind = options.controller;
    for item in set {
        let (k, v) = parse_set(item)?;
        apply_override(&mut scenario, kind, &k, v)?;
    }
    let report = design(&scenario, options)?;
    let sweep = if payloads.is_empty() {
        None
    } else {
        Some(payload_sweep(&scenario, options, payloads)?)
    };
    if json {
        let value = serde_json::json!({ "design": report, "payload_sweep": sweep });
        let text = serde_json::to_string_pretty(&value).map_err(|e| SimError::Inconsistent {
            field: "--json".into(),
            reason: e.to_string(),
        })?;
        out!("{text}");
    } else {
        emit(&format_design(&report))?;
        if let Some(rows) = &sweep {
            out!(
                "payload sweep (the scenario's gains, l1 = {}):",
                report.settings.gains.l1
            );
            emit(&format_payload_sweep(rows))?;
        }
    }
    if run {
        let m = &report.minimal;
        let mut minimal = scenario.clone();
        for (key, value) in [
            ("l1", m.l1),
            ("k", round_up(m.k)),
            ("k_e", round_up(m.k_e)),
            ("k_a", round_up(m.k_a).max(1e-3)),
        ] {
            apply_override(&mut minimal, kind, key, toml::Value::Float(value))?;
        }
        out!(
            "{:<54} {:>8} {:>13} {:>11} {:>18}",
            "run",
            "sampled",
            "transient um",
            "final um",
            "chattering mV"
        );
        for (label, s) in [("scenario gains", &scenario), ("minimal gains", &minimal)] {
            let d = design(s, options)?;
            let g = &d.settings.gains;
            let (result, _) = run_logged(s, kind, label, None)?;
            let mt = &result.metrics;
            out!(
                "{:<54} {:>8.3} {:>13.3} {:>11.3} {:>18.4}",
                format!(
                    "{label} (l1 {}, k {}, k_e {}, k_a {})",
                    g.l1, g.k, g.k_e, g.k_a
                ),
                d.sampled_gain,
                mt.transient * 1e6,
                mt.final_error * 1e6,
                mt.chattering * 1e3
            );
        }
    }
    Ok(())
}

fn cmd_paper(out_dir: &Path, profile: Profile, log: &LogArgs) -> Result<(), SimError> {
    std::fs::create_dir_all(out_dir).map_err(|source| SimError::Io {
        action: "cannot create the output folder",
        path: out_dir.to_path_buf(),
        source,
    })?;
    // The manifest of a previous run goes first: until the new one is written, last, the
    // folder says that its logs are not a complete set.
    let manifest = out_dir.join(PAPER_MANIFEST);
    if std::fs::symlink_metadata(&manifest).is_ok_and(|m| m.is_file()) {
        std::fs::remove_file(&manifest).map_err(|source| SimError::Io {
            action: "cannot remove the previous manifest",
            path: manifest.clone(),
            source,
        })?;
    }
    let mut rows = Vec::new();
    let mut log_error = None;
    let mut logs = Vec::new();
    for e in paper_experiments() {
        let scenario = arrc_sim::prepare(&e.scenario(profile)?, &RunOptions::default())?;
        let sink = LogSink::new(out_dir.join(e.file_name()), log_options(log, None));
        let label = format!("{} {}", e.scenario, e.label);
        let (result, logged) = run_logged(&scenario, e.controller, &label, Some(sink))?;
        match logged {
            Some(Err(err)) => {
                log_error.get_or_insert(err);
            }
            Some(Ok(path)) => logs.push(path),
            None => {}
        }
        rows.push((e, result));
    }
    out!("profile: {}", profile.name());
    emit(&format_table(&rows))?;
    if let Some(err) = log_error {
        return Err(err);
    }
    write_manifest(&manifest, profile, &logs)?;
    out!("logs: {}/*.mcap ({} files)", out_dir.display(), rows.len());
    Ok(())
}

/// The file `arrc-sim paper` writes last in its folder.
const PAPER_MANIFEST: &str = "manifest.toml";

/// The manifest of one `paper` run: its profile and each log's name, size and CRC32, written
/// (safely, like the logs) after every log is complete. A folder without it, or whose logs do
/// not match it, holds logs of an interrupted run or of several runs.
fn write_manifest(path: &Path, profile: Profile, logs: &[PathBuf]) -> Result<(), SimError> {
    use std::io::Write;
    let mut text = format!(
        "# Written by arrc-sim paper after its last log was complete: these logs are of one run.\n\
         profile = \"{}\"\n",
        profile.name()
    );
    for log in logs {
        let bytes = std::fs::read(log).map_err(|source| SimError::Io {
            action: "cannot read back the log",
            path: log.clone(),
            source,
        })?;
        let name = log
            .file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default();
        text.push_str(&format!(
            "\n[[log]]\nfile = {}\nbytes = {}\ncrc32 = \"{:08x}\"\n",
            toml::Value::String(name.into_owned()),
            bytes.len(),
            crc32fast::hash(&bytes)
        ));
    }
    let mut f = arrc_sim::mcap_log::ReplacingFile::create(path, &[])?;
    f.write_all(text.as_bytes())
        .map_err(|source| SimError::Io {
            action: "cannot write the manifest",
            path: path.to_path_buf(),
            source,
        })?;
    f.commit()?;
    Ok(())
}

/// Refuses a table path that is one of the sweep's own logs (`--logs DIR --out
/// DIR/run-0001.mcap`).
fn refuse_log_name(out: &Path, logs: &Path, total: usize) -> Result<(), SimError> {
    let name = out.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let is_log = name
        .strip_prefix("run-")
        .and_then(|r| r.strip_suffix(".mcap"))
        .and_then(|d| d.parse::<usize>().ok())
        .is_some_and(|i| i < total && arrc_sim::sweep::log_file_name(i, total) == name);
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let same_dir = match (std::fs::canonicalize(parent), std::fs::canonicalize(logs)) {
        (Ok(a), Ok(b)) => a == b,
        _ => parent == logs,
    };
    if is_log && same_dir {
        return Err(SimError::Inconsistent {
            field: "--out".into(),
            reason: format!(
                "`{}` is the log of run {} of this sweep in --logs; write the table elsewhere",
                arrc_sim::one_line(&out.display().to_string()),
                name.trim_start_matches("run-").trim_end_matches(".mcap")
            ),
        });
    }
    Ok(())
}

fn cmd_sweep(
    spec: &Path,
    jobs: Option<u64>,
    out: Option<&Path>,
    logs: Option<PathBuf>,
    log: &LogArgs,
) -> Result<(), SimError> {
    use arrc_sim::sweep::{write_csv, write_csv_file, Sweep, SweepOptions};
    let sweep = Sweep::from_file(spec)?;
    let total = sweep.len();
    let pb = std::io::stderr().is_terminal().then(|| {
        let pb = ProgressBar::new(total as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{msg:24} [{bar:40}] {pos}/{len} runs, ETA {eta}")
        {
            pb.set_style(style);
        }
        pb.set_message(arrc_sim::printable(&format!("sweep {}", spec.display())));
        pb
    });
    let tick = |done: usize, _total: usize| {
        if let Some(pb) = &pb {
            pb.set_position(done as u64);
        }
        true
    };
    let jobs = jobs.map(|j| usize::try_from(j).unwrap_or(usize::MAX));
    let protect = sweep.protected().to_vec();
    // Refused before any run: too many jobs, a table that would replace the spec, the
    // scenario, one of the run logs, or a symlink, FIFO, ...
    sweep.worker_threads(jobs)?;
    if let Some(path) = out {
        arrc_sim::mcap_log::check_target(path, &protect)?;
        if let Some(dir) = &logs {
            refuse_log_name(path, dir, total)?;
        }
    }
    let options = SweepOptions {
        jobs,
        logs,
        // The table is protected too; the sweep adds its spec and scenario files.
        log_options: log_options(log, out.map(Path::to_path_buf)),
        progress: Some(&tick),
    };
    let (rows, failed) = sweep.run_partial(&options);
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    let failed = match (out, failed) {
        (Some(path), None) => match write_csv_file(path, &sweep, &rows, &protect) {
            Ok(path) => {
                eprintln!(
                    "arrc-sim: {} runs -> {}",
                    rows.len(),
                    arrc_sim::one_line(&path.display().to_string())
                );
                return Ok(());
            }
            Err(e) => Some(e),
        },
        (_, failed) => failed,
    };
    // Standard output: the table, or when something failed the rows of every finished run
    // (none is lost to a table that cannot be written or a run that failed later).
    if out.is_none() || (failed.is_some() && !rows.is_empty()) {
        let mut text = Vec::new();
        write_csv(&mut text, &sweep, &rows).map_err(|source| SimError::Io {
            action: "cannot write the sweep table",
            path: PathBuf::from("-"),
            source,
        })?;
        emit(&String::from_utf8_lossy(&text))?;
        if failed.is_some() {
            eprintln!(
                "arrc-sim: the {} of {total} runs that finished are on standard output",
                rows.len()
            );
        }
    }
    if let Some(e) = failed {
        return Err(e);
    }
    Ok(())
}
