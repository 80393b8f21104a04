"""The `lsopa` command line: parses options, hands each command to the module that does it
(lsopa_cli.pipeline for the stages and blend; evaluation, library, batch and preview for the
others) and prints what they report.

Bad input (InputError) becomes one line on stderr and exit code 2, never a traceback.
Each command imports the pipeline (and with it scipy's optimisers, h5py, ...) when it runs,
so `lsopa --version`, `--help` and `config` start in about the time of numpy alone.
"""

from __future__ import annotations

# First, before anything imports numpy: BLAS on one thread, so the outputs never depend on the
# machine's thread settings (lsopa_cli/blas.py).
from .blas import pin_threads

pin_threads()

import functools
import signal
import sys
import time
from pathlib import Path

import click

from . import __version__
from .config import canonical_json, load_config, stage_config, with_frames, with_options, STAGE_SECTIONS
from .errors import InputError, Terminated, printable
from .fileio import atomic_write, check_output
from . import guard
from . import formats

EXIT_BAD_INPUT = 2


def _stop_on(signum, _frame):
    raise Terminated(signum, signal.Signals(signum).name)


def _clean_errors(fn):
    """Turn the errors a user can cause into one clear line and a non-zero exit, and SIGTERM or
    SIGHUP into a clean stop (temporary files removed, exit 128 + signal) as SIGINT is."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        for name in ("SIGTERM", "SIGHUP"):
            if hasattr(signal, name):
                signal.signal(getattr(signal, name), _stop_on)
        try:
            guard.check_command(click.get_current_context(silent=True))
            return fn(*args, **kwargs)
        except Terminated as stop:
            click.echo(f"lsopa: stopped by {stop.name}", err=True)
            sys.exit(128 + stop.signum)
        except InputError as err:
            click.echo(f"lsopa: error: {err}", err=True)
            sys.exit(EXIT_BAD_INPUT)
        except OSError as err:   # unreadable input, unwritable output, full disk
            where = f"{err.filename}: " if err.filename else ""
            click.echo(f"lsopa: error: {printable(where)}{printable(err.strerror or err)}", err=True)
            sys.exit(EXIT_BAD_INPUT)
        except KeyboardInterrupt:
            click.echo("lsopa: interrupted", err=True)
            sys.exit(130)
    return wrapper


def _timed(fn):
    """A stage command's `--time-file PATH`: its wall time in seconds, written there when the
    stage succeeds (the batch runners' transition table reads it; artifacts hold no times, so
    the same inputs give the same bytes). The clock starts once the stage's modules are loaded:
    the time is the stage's work, not the imports (the command's name is the stage's)."""
    @functools.wraps(fn)
    def wrapper(*args, time_file=None, **kwargs):
        if time_file:
            from . import pipeline
            pipeline.load_stage(click.get_current_context().info_name)
        t0 = time.perf_counter()
        result = fn(*args, **kwargs)
        if time_file:
            with atomic_write(time_file) as fh:
                fh.write(f"{time.perf_counter() - t0:.3f}\n")
        return result
    return wrapper


time_option = click.option("--time-file", type=click.Path(), default=None,
                           help="Also write the stage's wall time (seconds) to this file.")
config_option = click.option("--config", "config_path", type=click.Path(), default=None,
                             help="YAML config (any subset of configs/default.yaml's keys).")
output_option = click.option("-o", "--output", required=True, type=click.Path(),
                             help="File to write.")
time_files_option = click.option("--time-files", is_flag=True,
                                 help="Write each stage's wall time next to its file (FILE.time).")


def _config(config_path, frames=None, method=None, search=None) -> dict:
    return with_options(with_frames(load_config(config_path), frames), method, search)


class _Frames(click.ParamType):
    """--frames N' (an integer) or auto (transition.length)."""
    name = "N|auto"

    def convert(self, value, param, ctx):
        if value == "auto" or isinstance(value, int):
            return value
        try:
            return int(value)
        except ValueError:
            self.fail(f"{value!r} is not an integer or auto", param, ctx)


FRAMES = _Frames()


def _method_names() -> tuple[str, ...]:
    from .transition.methods import NAMES   # the methods' registry, loaded only when asked

    return NAMES


class _MethodChoice(click.Choice):
    """One of the transition methods. The choices are read from the methods' registry when a
    command parses or shows --method, so start-up (--version, config) imports no method."""

    def __init__(self):
        self.case_sensitive = True

    @property
    def choices(self) -> tuple[str, ...]:
        return _method_names()


class _MethodsOption(click.Option):
    """An option whose help names the transition methods ("{methods}" in its help), filled in
    from the methods' registry when the help is shown."""

    def get_help_record(self, ctx):
        template = self.help
        self.help = template.replace("{methods}", ",".join(_method_names()))
        try:
            return super().get_help_record(ctx)
        finally:
            self.help = template


search_option = click.option(
    "--search", type=float, is_flag=False, flag_value=1.0, default=None, metavar="[SECONDS]",
    help="Choose A's exit within its last SECONDS and B's entry within B's first SECONDS by the "
         "matching cost, keeping a cut only if its transition is no worse than the clips' ends "
         "make (default 1 s; pose methods; a gap continuation fills with the clips' own frames, "
         "from 1.25 s, keeps the ends). Default: solve.search.")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="lsopa")
def main():
    """Make the missing motion between two motion-capture clips (GPDM + LSOPA).

    Stages: ingest -> init -> fit -> solve -> refit -> export, each reading and writing HDF5
    artifacts; `blend` runs them all.
    """


@main.command("ingest", help=f"Read CLIP ({formats.kinds(labels=True)}) into a clip artifact.")
@click.argument("clip", type=click.Path())
@output_option
@click.option("--asf", type=click.Path(), default=None,
              help="Skeleton of an .amc clip (default: NN.asf next to NN_MM.amc).")
@click.option("--fps", type=float, default=None,
              help="Source frame rate (BVH: overrides the header's Frame Time; AMC: default 120).")
@click.option("--frames", "frame_range", default=None, metavar="START:END",
              help="Use only these source frames (0-based, END exclusive).")
@click.option("--keep-tpose/--drop-tpose", default=None, help="Keep a detected leading T-pose frame.")
@config_option
@time_option
@_clean_errors
@_timed
def ingest_cmd(clip, output, asf, fps, frame_range, keep_tpose, config_path):
    # The help (above) lists the kinds from the format registry, not by hand.
    from . import pipeline
    pipeline.run_ingest(clip, output, _config(config_path), asf=asf, fps=fps, frames=frame_range,
                        keep_tpose=keep_tpose)


@main.command("init")
@click.argument("clip_a", type=click.Path())
@click.argument("clip_b", type=click.Path())
@output_option
@config_option
@time_option
@_clean_errors
@_timed
def init_cmd(clip_a, clip_b, output, config_path):
    """Context windows of A and B as pose features, and their PCA latents."""
    from . import pipeline
    pipeline.run_init(clip_a, clip_b, output, _config(config_path))


@main.command("fit")
@click.argument("init_file", type=click.Path())
@output_option
@config_option
@click.option("--quiet", is_flag=True, help="No progress on stderr.")
@time_option
@_clean_errors
@_timed
def fit_cmd(init_file, output, config_path, quiet):
    """Fit the GPDM (MAP, L-BFGS-B) on the init artifact's two sequences."""
    from . import pipeline
    pipeline.run_fit(init_file, output, _config(config_path), quiet=quiet)


@main.command("solve")
@click.argument("model_file", type=click.Path())
@output_option
@click.option("--method", type=_MethodChoice(), default=None,
              help="Transition method (see README, 'Methods'). Default: solve.method.")
@click.option("--frames", type=FRAMES, default=None, help="N': transition frames at the model rate, or auto. Default: solve.frames.")
@search_option
@config_option
@time_option
@_clean_errors
@_timed
def solve_cmd(model_file, output, method, frames, search, config_path):
    """Make the transition from A's last to B's first frame by the chosen method: its frames (a pose
    method, such as the default continuation) or its latents, decoded at export (lsopa, linear, random)."""
    from . import pipeline
    pipeline.run_solve(model_file, output, _config(config_path, frames, method, search))


@main.command("refit")
@click.argument("transition_file", type=click.Path())
@output_option
@config_option
@click.option("--quiet", is_flag=True, help="No progress on stderr.")
@time_option
@_clean_errors
@_timed
def refit_cmd(transition_file, output, config_path, quiet):
    """Refit the GPDM on [A; transition; B] as one sequence (the paper's step 4)."""
    from . import pipeline
    pipeline.run_refit(transition_file, output, _config(config_path), quiet=quiet)


@main.command("export")
@click.argument("refit_file", type=click.Path())
@output_option
@click.option("--transition-only", is_flag=True, help="Write only the transition frames.")
@config_option
@time_option
@_clean_errors
@_timed
def export_cmd(refit_file, output, transition_only, config_path):
    """Write A, the transition and B (re-placed) as one BVH at A's frame rate."""
    from . import pipeline
    counts = pipeline.run_export(refit_file, output, _config(config_path), transition_only=transition_only)
    _report(output, counts)


@main.command("chain")
@click.argument("clip_a", type=click.Path())
@click.argument("clip_b", type=click.Path())
@click.option("--dir", "folder", required=True, type=click.Path(),
              help="Folder of the pair's stage artifacts (init.h5, model.h5, transition.h5, refit.h5).")
@output_option
@config_option
@time_files_option
@_clean_errors
def chain_cmd(clip_a, clip_b, folder, output, config_path, time_files):
    """init -> export of two clip artifacts in one process, every stage artifact written into
    --dir as the stage commands write it; one already there and current is kept."""
    from . import pipeline
    counts = pipeline.run_pair(clip_a, clip_b, folder, output, _config(config_path), time_files=time_files)
    _report(output, counts)


@main.command("part")
@click.argument("part_file", type=click.Path())
@click.option("--build", required=True, type=click.Path(),
              help="Directory of the batch's stage artifacts (BUILD/clips/<clip>.h5 read, BUILD/pairs/<A>--<B>/ written).")
@click.option("--out", required=True, type=click.Path(), help="Directory of the batch's BVHs.")
@click.option("-o", "--output", required=True, type=click.Path(),
              help="The part's done-stamp, written once every pair is blended.")
@config_option
@time_files_option
@_clean_errors
def part_cmd(part_file, build, out, output, config_path, time_files):
    """Every pair of a part file (`lsopa batch-rules` writes them) through `lsopa chain`'s steps,
    in one process; a pair whose files are as its last chain left them is kept."""
    from . import pipeline
    check_output(output)
    config = _config(config_path)
    done = pipeline.run_part(part_file, build, out, config, time_files=time_files)
    with atomic_write(output) as fh:
        fh.write(f"{done['pairs']} pairs done\n")
    click.echo(f"wrote {output}: {done['pairs']} pairs, {done['ran']} blended, {done['kept']} kept", err=True)


@main.command("blend")
@click.argument("clip_a", type=click.Path())
@click.argument("clip_b", type=click.Path())
@output_option
@config_option
@click.option("--frames", type=FRAMES, default=None,
              help="N': transition frames at the model rate, or auto: from what the transition must cover. "
                   "Default: solve.frames.")
@search_option
@click.option("--method", type=_MethodChoice(), default=None,
              help="Transition method (see README, 'Methods'). Default: solve.method.")
@click.option("--keep-artifacts", type=click.Path(), default=None,
              help="Keep the stage artifacts (a.h5, b.h5, init.h5, model.h5, transition.h5, refit.h5) here.")
@click.option("--asf-a", type=click.Path(), default=None, help="ASF of an .amc clip A.")
@click.option("--asf-b", type=click.Path(), default=None, help="ASF of an .amc clip B.")
@click.option("--fps-a", type=float, default=None, help="Frame rate of A (overrides its header).")
@click.option("--fps-b", type=float, default=None, help="Frame rate of B (overrides its header).")
@click.option("--keep-tpose/--drop-tpose", default=None, help="Keep detected leading T-pose frames.")
@click.option("--library", type=click.Path(), default=None,
              help="Folder of clips of A's skeleton a long transition may draw segments from (solve.library).")
@click.option("--quiet", is_flag=True, help="No progress on stderr.")
@_clean_errors
def blend_cmd(clip_a, clip_b, output, config_path, frames, search, method, keep_artifacts, asf_a, asf_b,
              fps_a, fps_b, keep_tpose, library, quiet):
    """One BVH: CLIP_A, a generated transition, then CLIP_B continuing from where it ends."""
    from . import pipeline
    config = _config(config_path, frames, method, search)
    if library is not None:
        if not Path(library).is_dir():
            raise InputError("not a folder of clips", library)
        config["solve"]["library"] = str(Path(library).resolve())
    counts = pipeline.blend(pipeline.ClipInput(clip_a, asf_a, fps_a), pipeline.ClipInput(clip_b, asf_b, fps_b),
                            output, config, keep_artifacts=keep_artifacts,
                            keep_tpose=keep_tpose, quiet=quiet)
    _report(output, counts)


def _report(output, counts) -> None:
    a, t = counts["a"], counts["transition"]
    click.echo(f"wrote {output}: {a} frames of A + {t} transition + {counts['b']} of B "
               f"(transition frames {a}:{a + t})", err=True)


@main.command("inspect")
@click.argument("artifact", type=click.Path())
@_clean_errors
def inspect_cmd(artifact):
    """Show what an artifact holds: its stage, inputs, config and array shapes."""
    from .artifacts import describe
    click.echo(describe(artifact))


@main.command("config")
@click.option("--stage", type=click.Choice(sorted(STAGE_SECTIONS)), default=None,
              help="Only the sections this stage reads.")
@config_option
@_clean_errors
def config_cmd(stage, config_path):
    """Print the effective (validated) config as canonical JSON."""
    config = _config(config_path)
    click.echo(canonical_json(stage_config(config, stage) if stage else config))


@main.command("batch-rules")
@click.argument("pairs", type=click.Path())
@click.option("--config", "config_path", default="configs/default.yaml", show_default=True,
              help="Config file the generated rules pass to every stage.")
@click.option("--build", default="build", show_default=True, help="Directory for stage artifacts.")
@click.option("--out", default="out/batch", show_default=True, help="Directory for the blended BVHs.")
@click.option("--lsopa", "lsopa_cmd", default="lsopa", show_default=True, help="How the rules call lsopa.")
@_clean_errors
def batch_rules_cmd(pairs, config_path, build, out, lsopa_cmd):
    """Print make rules that blend every `A B` pair of PAIRS through the stage artifacts."""
    from .batch import make_rules
    load_config(config_path)  # fail now, not in the middle of a make run
    click.echo(make_rules(pairs, config_path, build=build, out=out, lsopa=lsopa_cmd), nl=False)


@main.command("pairs")
@click.argument("folder", type=click.Path())
@click.option("--all", "all_pairs", is_flag=True, help="Every ordered pair of clips that share a skeleton.")
@click.option("--from", "clip_from", type=click.Path(), default=None, help="Clip A of every pair ...")
@click.option("--to", type=click.Path(), default=None, help="... into every clip of this folder.")
@click.option("--within", "subject", default=None, metavar="SUBJECT", help="Every pair within one CMU subject.")
@output_option
@_clean_errors
def pairs_cmd(folder, all_pairs, clip_from, to, subject, output):
    """Write the pairs file (`A B` a line) of a folder of clips, for `make batch` or Snakemake."""
    from .library import make_pairs, pairs_text

    modes = [m for m, on in (("all", all_pairs), ("from", clip_from or to), ("within", subject)) if on]
    if len(modes) != 1:
        raise InputError("give one of --all, --from A --to DIR, --within SUBJECT")
    pairs = make_pairs(folder, modes[0], clip_from, to, subject, warn=lambda m: click.echo(f"warning: {m}", err=True),
                       output=output)
    check_output(output)
    with atomic_write(output) as fh:
        fh.write(pairs_text(pairs, f"lsopa pairs {folder} --{modes[0]}: {len(pairs)} pairs"))
    click.echo(f"wrote {output}: {len(pairs)} pairs", err=True)


@main.command("table")
@click.argument("pairs", type=click.Path())
@click.option("--build", default="build", show_default=True, help="Directory of the batch's stage artifacts.")
@click.option("--out", default="out/batch", show_default=True, help="Directory of the batch's BVHs.")
@output_option
@_clean_errors
def table_cmd(pairs, build, out, output):
    """The transition table of a batch run: one row per pair of PAIRS, worst first (CSV + JSON)."""
    from .library import transition_table, write_table

    guard.check_not_over(Path(output).with_suffix(".json"), [pairs], "the pairs file", "the table's JSON")
    rows = transition_table(pairs, build, out)
    csv_path, json_path = write_table(rows, output, protect=[pairs, *{c for r in rows for c in (r["a"], r["b"])}])
    from .evaluation.pairs import SEPARATE
    bad = sum(any(k not in SEPARATE for k in r["failed_limits"]) for r in rows)
    click.echo(f"wrote {csv_path} and {json_path}: {len(rows)} transitions, {bad} outside the limits "
               f"({', '.join(SEPARATE)} apart)", err=True)


@main.command("evaluate")
@click.argument("take", required=False, type=click.Path())
@click.option("--asf", type=click.Path(), default=None, help="Skeleton of an .amc take.")
@click.option("--fps", type=float, default=None, help="Source frame rate of the take.")
@click.option("--gap", default=None, metavar="START:LENGTH",
              help="Frames to cut, at the model rate (e.g. 300:15) or in seconds (10s:0.5s).")
@click.option("--context", type=float, default=None,
              help="Seconds of context each side (default: init.context_a frames at model_fps).")
@click.option("--methods", cls=_MethodsOption, default=None, help="Comma-separated, of {methods} (default all).")
@click.option("--suite", type=click.Path(), default=None, help="Run every case of a suite YAML.")
@click.option("--no-figures", is_flag=True, help="Skip the PNG figures of a single case.")
@click.option("-o", "--output", required=True, type=click.Path(), help="Output folder.")
@config_option
@_clean_errors
def evaluate_cmd(take, asf, fps, gap, context, methods, suite, no_figures, output, config_path):
    """Gap filling on a real take: cut a gap, fill it with each method, measure against the truth."""
    from .evaluation.cases import Case, load_suite, parse_gap, parse_methods
    from .evaluation.report import run_suite, write_case
    from .evaluation.runner import evaluate_case

    config = _config(config_path)
    model_fps = float(config["init"]["model_fps"])
    if context is not None and not (context > 0 and context != float("inf")):
        raise InputError(f"--context must be seconds > 0, got {context}")
    if suite:
        if take or gap or asf or fps is not None or methods or no_figures:
            raise InputError("--suite takes its cases, methods, skeletons and frame rates from the "
                             "suite file; give either --suite or TAKE --gap [options], not both")
        from .config import read_yaml
        from .evaluation.pairs import SEPARATE, is_pairs_suite, load_pairs, run_pairs

        if is_pairs_suite(read_yaml(suite, "suite")):
            if context is not None:
                raise InputError("--context does not apply to a pairs suite (its 'window' key sets the "
                                 "seconds of each clip it compares with)")
            summary = run_pairs(load_pairs(suite), config, output, progress=_progress_bar)
            passed = {m: f"{s['passed']}/{s['cases']}" for m, s in summary["methods"].items()}
            click.echo(f"wrote {output}/summary.md: {len(summary['cases'])} transitions; passing every "
                       f"limit ({', '.join(SEPARATE)} apart): " + ", ".join(f"{m} {v}" for m, v in passed.items()),
                       err=True)
            return
        spec = load_suite(suite, model_fps)
        if context is not None:
            spec["context"] = context
        summary = run_suite(spec, config, output, progress=_progress_bar)
        best = min(summary["methods"], key=lambda m: summary["methods"][m]["mean_er_cm"])
        click.echo(f"wrote {output}/summary.md: {len(summary['cases'])} cases; lowest mean Er: {best} "
                   f"({summary['methods'][best]['mean_er_cm']:.2f} cm)", err=True)
        return
    if not take or not gap:
        raise InputError("evaluate needs TAKE and --gap START:LENGTH (or --suite FILE)")
    start, length = parse_gap(gap, model_fps)
    case = Case(f"{Path(take).stem}@{start}:{length}", take, start, length, asf, fps)
    result = evaluate_case(case, config, parse_methods(methods), context)
    write_case(result, output, figures=not no_figures)
    for name, m in result.metrics["methods"].items():
        click.echo(f"{name:8s} mean Er {m['mean_er_cm']:7.2f} cm  (root-relative {m['mean_er_rel_cm']:.2f})", err=True)


def _progress_bar(done: int, total: int, name: str) -> None:
    width = 30
    filled = int(width * done / max(total, 1))
    end = "\n" if done == total else ""
    click.echo(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {name:40.40s}", err=True, nl=False)
    if end:
        click.echo("", err=True)


@main.command("plot")
@click.argument("clip_a", type=click.Path())
@click.argument("clip_b", type=click.Path())
@click.option("-o", "--output", required=True, type=click.Path(), help="Output folder.")
@click.option("--asf-a", type=click.Path(), default=None, help="ASF of an .amc clip A.")
@click.option("--asf-b", type=click.Path(), default=None, help="ASF of an .amc clip B.")
@click.option("--fps-a", type=float, default=None, help="Source frame rate of clip A.")
@click.option("--fps-b", type=float, default=None, help="Source frame rate of clip B.")
@click.option("--frames", type=int, default=None, help="N': transition frames at the model rate. Default: solve.frames.")
@click.option("--methods", cls=_MethodsOption, default="lsopa,linear,random", show_default=True,
              help="Comma-separated, of {methods}.")
@config_option
@_clean_errors
def plot_cmd(clip_a, clip_b, output, asf_a, asf_b, fps_a, fps_b, frames, methods, config_path):
    """Filmstrip and latent figures of transitions from CLIP_A to CLIP_B, one row per method."""
    from . import pipeline
    from .evaluation.cases import parse_methods
    from .evaluation.compare import compare_blend

    for path in compare_blend(pipeline.ClipInput(clip_a, asf_a, fps_a), pipeline.ClipInput(clip_b, asf_b, fps_b),
                              _config(config_path, frames), output, methods=parse_methods(methods)):
        click.echo(f"wrote {path}", err=True)


@main.command("preview")
@click.argument("bvh", type=click.Path())
@click.option("-o", "--output", required=True, type=click.Path(),
              help="OUT.gif, OUT.mp4 (needs ffmpeg) or OUT.png (a strip of frames).")
@click.option("--transition", default=None, metavar="START:END",
              help="Output frames to colour as the transition (0-based, END exclusive), as "
                   "`lsopa blend` reports them; only they and 0.5 s each side are shown.")
@click.option("--all", "whole", is_flag=True, help="Show the whole file, not just around the transition.")
@click.option("--frames", "strip_frames", type=int, default=8, show_default=True,
              help="Frames in a .png strip.")
@_clean_errors
def preview_cmd(bvh, output, transition, whole, strip_frames):
    """A stick figure of BVH from the side and from above, ground drawn, contacts marked."""
    from .preview import preview_bvh

    span = None
    if transition is not None:
        parts = transition.split(":")
        try:
            span = tuple(int(p) for p in parts)
            if len(span) != 2 or span[0] < 0 or span[1] <= span[0]:
                raise ValueError
        except ValueError:
            raise InputError(f"--transition must be START:END with 0 <= START < END, got {transition!r}") from None
    preview_bvh(bvh, output, transition=span, n=strip_frames, whole=whole)
    click.echo(f"wrote {output}", err=True)
