"""``make experiments``: Snakemake on ``workflow/Snakefile``, its log cut down to what a person reads.

    python -m parking.workflow.pipeline [SNAKEMAKE OPTIONS...]

runs ``snakemake -s workflow/Snakefile --keep-going --rerun-incomplete`` with
the options given (``--cores 2``, ``--forceall``, a target, ``--executor
slurm``, ...) and passes its output through, less Snakemake's bookkeeping
(the job table, timestamps, "Select jobs to execute", the rule blocks, the
shell command of a failed job). What is left: one line when a job starts and
one when it ends (printed by the job, :mod:`.runner`), Snakemake's progress
("3 of 14 steps (21%) done"), each failure with its parameters and the line
that raised, and the summary of every run; in a dry run (``-n``), each job
that would run with the reason it is due. The exit status is Snakemake's.

Ctrl-C reaches Snakemake and its jobs directly (they share the terminal's
process group); Snakemake then removes the outputs of the jobs it stops, so
the next run redoes exactly those. This launcher only waits for it to finish.
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys

from parking import paths

SNAKEFILE = paths.ROOT / "workflow" / "Snakefile"

NOISE = [re.compile(p) for p in (
    r"^Assuming unrestricted shared filesystem usage\.$",
    r"^Building DAG of jobs\.\.\.$",
    r"^Using shell: ",
    r"^Provided (cores|resources|remote nodes): ",
    r"^Rules claiming more threads will be scaled down\.$",
    r"^Select jobs to execute\.\.\.$",
    r"^Execute \d+ jobs\.\.\.$",
    r"^\[\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4}\]$",
    r"^Finished jobid: \d+ \(Rule: .*\)$",
    r"^RuleException:$",
    r"^CalledProcessError in file ",
    r"^Command '.*' returned non-zero exit status \d+\.$",
    r"^Removing output files of failed job ",
    r"^  File \".*Snakefile\", line \d+, in <module>$",
    r"^Shutting down, this might take some time\.$",
)]
# Blocks that start with such a line and go on with indented lines (or a table) up to a blank line.
BLOCKS = [re.compile(p) for p in (r"^Job stats:$", r"^(local)?rule \S+:$", r"^Error in rule \S+:$",
                                  r"^(localcheckpoint|checkpoint) \S+:$", r"^Reasons:$")]
DRY_RUN = ("-n", "--dry-run", "--dryrun")


def quiet(lines):
    """The lines worth reading, from Snakemake's. Of a dry run's job blocks, each job's rule and the reason
    it is due ("would run run_06_figures45: Missing output files: build/runs/...")."""
    in_block, rule = False, None
    for line in lines:
        text = line.rstrip("\n")
        if in_block:
            reason = re.match(r"^\s+reason: (.*)$", text)
            if reason and rule:
                yield f"would run {rule}: {reason.group(1)}\n"
                continue
            if text.startswith((" ", "\t", "-", "job ", "total ")) or re.match(r"^\S+\s+\d+$", text):
                continue
            in_block = False
            if not text.strip():
                continue
        if any(p.match(text) for p in BLOCKS):
            in_block = True
            named = re.match(r"^(?:local)?rule (\S+):$", text)
            rule = named.group(1) if named else None
            continue
        if any(p.match(text) for p in NOISE):
            continue
        yield line


def check_counts(argv) -> str | None:
    """A message if ``--cores``/``--jobs`` is not a positive number (Snakemake waits forever on 0)."""
    for i, arg in enumerate(argv):
        name, _, value = arg.partition("=")
        if name in ("--cores", "-c", "--jobs", "-j"):
            value = value if _ else (argv[i + 1] if i + 1 < len(argv) else "")
            if value != "all" and not (value.isdigit() and int(value) > 0):
                return f"{name} must be a positive number of jobs at a time (or 'all'), not {value!r}"
    return None


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    problem = check_counts(argv)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    # A dry run keeps Snakemake's job blocks, for the reason each job is due (quiet() keeps just that).
    dry_run = any(a in DRY_RUN for a in argv)
    command = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--keep-going", "--rerun-incomplete",
               "--quiet", *(["host"] if dry_run else ["rules", "host"]), "--nocolor", *argv]
    # Ctrl-C goes to the whole process group; Snakemake handles it, this process waits for it. (A handler,
    # not SIG_IGN, which Snakemake would inherit.)
    signal.signal(signal.SIGINT, lambda signum, frame: None)
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1,
                            cwd=paths.ROOT)
    for line in quiet(proc.stdout):
        sys.stdout.write(line)
        sys.stdout.flush()
    return proc.wait()


if __name__ == "__main__":
    sys.exit(main())
