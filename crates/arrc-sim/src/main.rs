//! `arrc-sim`: run the paper's experiments and single scenarios from the command line.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use arrc_sim::{
    apply_override, config_json, format_table, paper_experiments, run, ControllerKind, Hooks,
    LogMetadata, LogWriter, Profile, RunOptions, RunResult, Scenario, SimError,
};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

/// Simulator of the linear-motor stage of Xu & Yao, "On the design of adaptive robust
/// repetitive controllers", with the paper's controllers.
#[derive(Parser)]
#[command(name = "arrc-sim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario with one controller and print its metrics per period.
    Run {
        /// A preset name (see `arrc-sim scenarios`) or a TOML file.
        #[arg(long)]
        scenario: String,
        /// arc, arrc, dtrc or pid.
        #[arg(long)]
        controller: String,
        /// Noise seed (replaces the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        /// Duration in seconds (replaces the scenario's).
        #[arg(long)]
        duration: Option<f64>,
        /// Write the run to this MCAP file.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scenario or controller parameter: KEY=VALUE (TOML value), repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Unmodelled parts: `ideal` (the preset as is) or `paper` (calibrated noise and cogging).
        #[arg(long, default_value = "ideal", value_parser = ["ideal", "paper"])]
        profile: String,
    },
    /// Run every experiment of the paper, print one table and write one MCAP per run.
    Paper {
        /// Folder for the MCAP logs.
        #[arg(long, default_value = "out/paper")]
        out_dir: PathBuf,
        /// Unmodelled parts: `paper` (calibrated noise and cogging, default) or `ideal`.
        #[arg(long, default_value = "paper", value_parser = ["ideal", "paper"])]
        profile: String,
    },
    /// List the preset scenarios.
    Scenarios,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scenario,
            controller,
            seed,
            duration,
            out,
            set,
            profile,
        } => cmd_run(
            &scenario,
            &controller,
            seed,
            duration,
            out.as_deref(),
            &set,
            profile_of(&profile),
        ),
        Command::Paper { out_dir, profile } => cmd_paper(&out_dir, profile_of(&profile)),
        Command::Scenarios => cmd_scenarios(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("arrc-sim: error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Writes to stdout; a closed pipe (`arrc-sim run ... | head`) becomes an error, not a panic.
fn emit(text: &str) -> Result<(), SimError> {
    use std::io::Write;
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
    Ok(())
}

/// The profile clap already checked (`ideal` or `paper`).
fn profile_of(name: &str) -> Profile {
    Profile::from_name(name).unwrap_or_default()
}

/// A preset name, or else a TOML file.
fn load_scenario(name: &str) -> Result<Scenario, SimError> {
    if Scenario::preset_names().contains(&name) {
        return Scenario::preset(name);
    }
    if Path::new(name).exists() || name.ends_with(".toml") {
        return Scenario::from_file(name);
    }
    Scenario::preset(name)
}

fn parse_set(item: &str) -> Result<(String, toml::Value), SimError> {
    let bad = |reason: String| SimError::Inconsistent {
        field: "--set".into(),
        reason,
    };
    let (k, v) = item
        .split_once('=')
        .ok_or_else(|| bad(format!("`{item}` is not KEY=VALUE")))?;
    let doc = format!("v = {v}");
    let value = doc
        .parse::<toml::Table>()
        .ok()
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
    pb.set_message(label.to_string());
    Some(pb)
}

fn metadata(scenario: &Scenario, kind: ControllerKind) -> Result<LogMetadata, SimError> {
    Ok(LogMetadata {
        scenario_toml: scenario.to_toml_string()?,
        controller: kind.name().to_string(),
        controller_params: config_json(kind, &scenario.controller)?,
        seed: scenario.seed,
        sample_rate_hz: scenario.sample_rate_hz,
    })
}

/// Runs with a progress bar; `writer` (created before the run) receives the trace.
fn run_logged(
    scenario: &Scenario,
    kind: ControllerKind,
    label: &str,
    writer: Option<LogWriter>,
) -> Result<RunResult, SimError> {
    let pb = progress_bar(scenario.samples(), label);
    let mut tick = |done: u64, _total: u64| {
        if let Some(pb) = &pb {
            pb.set_position(done);
        }
    };
    let hooks = Hooks {
        progress: Some(&mut tick),
    };
    let result = run(scenario, kind, &RunOptions::default(), hooks)?;
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    if let Some(mut w) = writer {
        let mut k = 0usize;
        while let Some(s) = result.trace.sample(k) {
            w.write(k as u64, &s)?;
            k += 1;
        }
        w.finish()?;
    }
    Ok(result)
}

#[allow(clippy::too_many_arguments)] // one per CLI option
fn cmd_run(
    name: &str,
    controller: &str,
    seed: Option<u64>,
    duration: Option<f64>,
    out: Option<&Path>,
    set: &[String],
    profile: Profile,
) -> Result<(), SimError> {
    let kind: ControllerKind = controller.parse()?;
    let mut scenario = profile.apply(load_scenario(name)?);
    for item in set {
        let (k, v) = parse_set(item)?;
        apply_override(&mut scenario, kind, &k, v)?;
    }
    let scenario = arrc_sim::prepare(
        &scenario,
        &RunOptions {
            seed,
            duration_s: duration,
        },
    )?;
    // The log is opened before the run so that an unwritable path fails first.
    let writer = match out {
        Some(p) => Some(LogWriter::create(p, &metadata(&scenario, kind)?)?),
        None => None,
    };
    let result = run_logged(
        &scenario,
        kind,
        &format!("{} {}", scenario.name, kind),
        writer,
    )?;
    let m = &result.metrics;
    out!(
        "scenario {} | controller {} | seed {} | {} samples | held {}",
        scenario.name,
        kind,
        scenario.seed,
        result.trace.len(),
        result.trace.held
    );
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
    out!(
        "transient {:.3} um | final {:.3} um | convergence {:.4} s | chattering {:.4} mV",
        m.transient * 1e6,
        m.final_error * 1e6,
        m.convergence_time,
        m.chattering * 1e3
    );
    if let Some(p) = out {
        out!("log: {}", p.display());
    }
    Ok(())
}

fn cmd_paper(out_dir: &Path, profile: Profile) -> Result<(), SimError> {
    std::fs::create_dir_all(out_dir).map_err(|source| SimError::Io {
        action: "cannot create the output folder",
        path: out_dir.to_path_buf(),
        source,
    })?;
    let mut rows = Vec::new();
    for e in paper_experiments() {
        let scenario = arrc_sim::prepare(&e.scenario(profile)?, &RunOptions::default())?;
        let path = out_dir.join(e.file_name());
        let writer = LogWriter::create(&path, &metadata(&scenario, e.controller)?)?;
        let label = format!("{} {}", e.scenario, e.label);
        let result = run_logged(&scenario, e.controller, &label, Some(writer))?;
        rows.push((e, result));
    }
    out!("profile: {}", profile.name());
    emit(&format_table(&rows))?;
    out!("logs: {}/*.mcap ({} files)", out_dir.display(), rows.len());
    Ok(())
}
