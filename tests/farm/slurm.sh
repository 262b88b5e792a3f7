#!/bin/sh
# slurm.sh — `pseq farm` on a real Slurm (issue 16). Starts munged,
# slurmctld and slurmd of its own (a generated slurm.conf: one node with
# this machine's cores, loopback only, ports the kernel picks, state in the
# test's temporary folder, no cgroup plugins), then:
#  - renders a small animation as a job array of bands plus the join job and
#    checks every image is the same bytes (cmp) as a local `pseq render`;
#  - cancels one task on purpose (scancel): the farm exits 1 naming the
#    frames, the cancelled piece left no file, and running the command again
#    submits only the missing pieces;
#  - fails a task once: --retry 1 resubmits it and the render completes;
#  - refuses bad input before submitting: an unknown partition, a scene that
#    does not parse, an unreachable controller (one line each);
# and stops every daemon it started by its pid file, leaving nothing behind.
# Run by `make check-farm` (and .ci/run), not by `make check`.
set -u
: "${PSEQ:?}" "${top_builddir:?}"
for tool in munged slurmctld slurmd sbatch squeue scancel sinfo; do
  command -v "$tool" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin
  command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: $tool not installed (setup.sh installs slurm-wlm, munge)"; exit 77; }
done
PYTHON=${PYTHON3_SYSTEM:-/usr/bin/python3}
MAKE_VOLUME="$top_builddir/tests/render/make-volume"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-farm.XXXXXX") || exit 1
chmod 755 "$tmp" # munged wants its socket's folders searchable by all
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# Stop what we started, by pid file: first the jobs, then slurmd,
# slurmctld, munged; wait until each has gone, then remove the folder.
stop_all() {
  if [ -f "$tmp/slurmctld.pid" ]; then
    for id in $(squeue --noheader --format=%F 2>/dev/null | sort -u); do scancel "$id" 2>/dev/null; done
  fi
  for pidfile in "$tmp/slurmd.pid" "$tmp/slurmctld.pid" "$tmp/munge/munged.pid"; do
    [ -s "$pidfile" ] || continue
    pid=$(cat "$pidfile")
    kill "$pid" 2>/dev/null
    n=0
    while kill -0 "$pid" 2>/dev/null && [ $n -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
    kill -0 "$pid" 2>/dev/null && { kill -9 "$pid" 2>/dev/null; echo "FAIL: $pidfile: pid $pid did not stop on SIGTERM"; }
  done
  rm -rf "$tmp"
}
trap 'stop_all' EXIT
trap 'exit 1' INT TERM

# ---- the cluster ----
mkdir "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
sock="$tmp/munge/munge.socket"
# as root munged needs --force to accept root-owned files; as a user it runs as that user
force=""; [ "$(id -u)" = 0 ] && force=--force
munged $force --socket="$sock" --key-file="$tmp/munge/munge.key" --pid-file="$tmp/munge/munged.pid" \
  --log-file="$tmp/munge/munged.log" --seed-file="$tmp/munge/munged.seed" ||
  { cat "$tmp/munge/munged.log"; echo "munged did not start"; exit 1; }

ports=$("$PYTHON" -c 'import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])') || { echo "no free ports"; exit 1; }
set -- $ports
user=$(id -un)
cat > "$tmp/slurm.conf" <<EOF
ClusterName=pseqfarmtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$1
SlurmdPort=$2
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
KillWait=2
NodeName=pseqfarm NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$(nproc)
PartitionName=work Nodes=pseqfarm Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -f "$SLURM_CONF" || { cat "$tmp/log/slurmctld.log"; echo "slurmctld did not start"; exit 1; }
slurmd -f "$SLURM_CONF" -N pseqfarm || { cat "$tmp/log/slurmd.log"; echo "slurmd did not start"; exit 1; }
n=0
until [ "$(sinfo --noheader --format=%t 2>/dev/null)" = idle ]; do
  n=$((n + 1))
  [ $n -gt 60 ] && { tail -5 "$tmp"/log/*.log; echo "the node did not come up"; exit 1; }
  sleep 0.5
done

# ---- the scene: an animation of 4 frames, 2 bands, 2 frames per task ----
cd "$tmp" || exit 1
"$MAKE_VOLUME" light.pseq 16 64x32 half || { echo "make-volume failed"; exit 1; }
cat > scene.json <<'EOF'
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "fov": 50, "position": [0.7, 0.35, 0.0], "look_at": [0, -0.05, 0],
              "up": [0, 1, 0], "width": 40, "height": 30 },
  "light": { "file": "light.pseq", "mode": "reprojected" },
  "backplate": "environment",
  "materials": { "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] },
                 "chrome": { "type": "mirror", "color": [0.9, 0.9, 0.9] } },
  "objects": [
    { "type": "rectangle", "center": [0, -0.15, 0], "u": [0.3, 0, 0], "v": [0, 0, 0.35], "material": "white" },
    { "type": "sphere", "center": [0, -0.05, -0.1], "radius": 0.08, "material": "chrome",
      "motion": [ { "frames": [0, 3], "path": [0.0, 0.15] } ] }
  ],
  "render": { "samples": 4, "max_depth": 3, "seed": 7, "threads": 2, "frames": [0, 3] }
}
EOF
mkdir local farm killed retried
# OpenImageIO stamps each EXR with the time it was written, unless
# SOURCE_DATE_EPOCH fixes it (sbatch passes the environment to the tasks)
SOURCE_DATE_EPOCH=1700000000; export SOURCE_DATE_EPOCH
"$PSEQ" render -q scene.json -o local/out.exr || { echo "the local render failed"; exit 1; }

# every image of `dir` the same bytes as the local render's
same_as_local() {
  for f in 0000 0001 0002 0003; do
    for ext in exr png; do
      cmp -s "local/out.$f.$ext" "$1/out.$f.$ext" || fail "$1/out.$f.$ext is not the local render's bytes"
    done
  done
}
farm() { timeout 180 "$PSEQ" farm render scene.json --tiles 2 --chunk 2 --poll 0.3 "$@"; }

# --dry-run: the scripts, nothing submitted
farm -o farm/out.exr --dry-run > dry.txt 2>&1 || fail "--dry-run exited $?: $(cat dry.txt)"
grep -q '^#SBATCH --array=0-3$' dry.txt || fail "--dry-run: no 4-task render array: $(cat dry.txt)"
grep -q '^#SBATCH --kill-on-invalid-dep=yes$' dry.txt || fail "--dry-run: the join does not cancel on a failure"
grep -q '^#SBATCH --dependency=afterok:' dry.txt || fail "--dry-run: the join waits for nothing"
[ -e farm/out.farm ] && fail "--dry-run made the farm folder"

# the whole animation on the cluster
farm -o farm/out.exr --wait > farm.txt 2>&1 || fail "farm render exited $?: $(cat farm.txt)"
grep -q '^submitted job [0-9]*: render, 4 tasks$' farm.txt || fail "no render array of 4 tasks: $(cat farm.txt)"
grep -q '^submitted job [0-9]*: join, 2 tasks$' farm.txt || fail "no join of 2 tasks: $(cat farm.txt)"
grep -q '^done: every output is there' farm.txt || fail "no completion line: $(cat farm.txt)"
same_as_local farm
# again: nothing is missing, nothing is submitted
farm -o farm/out.exr --wait > again.txt 2>&1 || fail "a second farm render exited $?"
grep -q 'nothing to do' again.txt || fail "a finished farm submitted again: $(cat again.txt)"

# tasks run through a wrapper: the first time, the band 1 task of frames
# 2-3 fails (MODE=fail), or renders with so many samples that it is still
# rendering when the test cancels it (MODE=kill)
cat > slow-pseq <<EOF
#!/bin/sh
case "\$*" in *"--frames 2-3 "*"--tile 1/2"*)
  if [ ! -e "$tmp/\$MODE.once" ]; then
    : > "$tmp/\$MODE.once"
    [ "\$MODE" = fail ] && { echo "failing on purpose" >&2; exit 3; }
    echo "\${SLURM_ARRAY_JOB_ID}_\${SLURM_ARRAY_TASK_ID}" > "$tmp/slow.task"
    exec "$PSEQ" "\$@" --samples 1000000
  fi ;;
esac
exec "$PSEQ" "\$@"
EOF
chmod +x slow-pseq

# scancel one task: exit 1 naming the frames, nothing of it on disk
MODE=kill farm -o killed/out.exr --wait --pseq "$tmp/slow-pseq" > killed.txt 2>&1 &
farm_pid=$!
n=0
until [ -s slow.task ] || [ $n -gt 300 ]; do sleep 0.2; n=$((n + 1)); done
sleep 1 # pseq is rendering
[ -s slow.task ] && scancel "$(cat slow.task)" || fail "the slow task never started"
wait $farm_pid
status=$?
[ $status -eq 1 ] || fail "farm render with a cancelled task exited $status: $(cat killed.txt)"
grep -q '^pseq farm render: frames 2-3, band 1 of 2: render task failed; its log: ' killed.txt ||
  fail "the cancelled band is not named: $(cat killed.txt)"
# the join waits for the whole array (afterok): one failed band cancels it
log=$(sed -n 's/^pseq farm render: frames 2-3, band 1 of 2: render task failed; its log: //p' killed.txt)
grep -q 'stopped by SIGTERM; its temporary files are removed' "$log" 2>/dev/null ||
  fail "the cancelled pseq did not stop on SIGTERM: $(cat "$log" 2>&1)"
for f in 0-1 2-3; do
  grep -q "^pseq farm render: frames $f: join task did not run" killed.txt ||
    fail "frames $f are not named as not done: $(cat killed.txt)"
done
grep -q '^pseq farm render: 2 of 2 pieces not done after 1 attempt$' killed.txt || fail "no summary: $(cat killed.txt)"
for f in 0002 0003; do
  [ -e "killed/out.$f.tile1-of-2.exr" ] && fail "the cancelled task left killed/out.$f.tile1-of-2.exr"
  [ -e "killed/out.$f.exr" ] && fail "frame $f was joined without its band 1"
done
ls killed | grep -q 'tmp-' && fail "temporaries left behind: $(ls killed)"
for band in 0000.tile0-of-2 0000.tile1-of-2 0001.tile0-of-2 0001.tile1-of-2 0002.tile0-of-2 0003.tile0-of-2; do
  [ -s "killed/out.$band.exr" ] || fail "killed/out.$band.exr: a band whose task ran is missing"
done
# running it again submits only what is missing: that band, and the joins
MODE=kill farm -o killed/out.exr --wait --pseq "$tmp/slow-pseq" > rerun.txt 2>&1 || fail "the re-run exited $?: $(cat rerun.txt)"
grep -q '^submitted job [0-9]*: render, 1 task$' rerun.txt || fail "the re-run did not submit only the band: $(cat rerun.txt)"
grep -q '^submitted job [0-9]*: join, 2 tasks$' rerun.txt || fail "the re-run did not submit the joins: $(cat rerun.txt)"
same_as_local killed

# a task that fails once: --retry 1 resubmits only it
MODE=fail farm -o retried/out.exr --retry 1 --pseq "$tmp/slow-pseq" > retried.txt 2>&1 ||
  fail "--retry 1 exited $?: $(cat retried.txt)"
grep -q '^resubmitted job [0-9]*: render, 1 task$' retried.txt || fail "--retry did not resubmit the band: $(cat retried.txt)"
grep -q '^resubmitted job [0-9]*: join, 2 tasks$' retried.txt || fail "--retry did not resubmit the join: $(cat retried.txt)"
same_as_local retried

# bad input: one line each, nothing submitted
queued() { squeue --noheader --states=all --format=%F | sort -u | wc -l; }
before=$(queued)
one_line() { # $1 what, $2 expected status, $3 pattern; runs the rest
  what=$1 want=$2 pattern=$3; shift 3
  "$@" > bad.out 2> bad.err
  status=$?
  [ $status -eq "$want" ] || fail "$what: exited $status, expected $want: $(cat bad.err)"
  [ "$(wc -l < bad.err)" -eq 1 ] || fail "$what: stderr is not one line: $(cat bad.err)"
  grep -q -- "$pattern" bad.err || fail "$what: stderr lacks '$pattern': $(cat bad.err)"
}
mkdir bad
one_line "unknown partition" 1 "partition 'nosuch' does not exist (the cluster has: work)" \
  farm -o bad/out.exr --partition nosuch
echo '{ "probeseq_render": 1, "camera": ' > broken.json
one_line "broken scene" 1 "broken.json" "$PSEQ" farm render broken.json -o bad/out.exr
sed "s/^SlurmctldPort=.*/SlurmctldPort=1/" "$SLURM_CONF" > dead.conf
one_line "unreachable controller" 1 "the Slurm controller does not answer" \
  env SLURM_CONF="$tmp/dead.conf" "$PSEQ" farm render scene.json -o bad/out.exr
[ "$(queued)" -eq "$before" ] || fail "bad input submitted a job"
[ -e bad/out.farm ] && fail "bad input made the farm folder"

# assemble and convert: one task per input, outputs into a folder
cp light.pseq a.pseq && cp light.pseq b.pseq
mkdir small
timeout 120 "$PSEQ" farm convert a.pseq b.pseq --into small --wait --poll 0.3 -- --size 16x8 > convert.txt 2>&1 ||
  fail "farm convert exited $?: $(cat convert.txt)"
grep -q '^submitted job [0-9]*: convert, 2 tasks$' convert.txt || fail "no convert array of 2: $(cat convert.txt)"
for x in a b; do
  "$PSEQ" convert $x.pseq local-$x.pseq --size 16x8 -q || fail "local convert of $x failed"
  [ -s small/$x.pseq ] || fail "small/$x.pseq missing"
  "$PSEQ" info small/$x.pseq | grep -q '16x8' || fail "small/$x.pseq is not 16x8: $("$PSEQ" info small/$x.pseq | head -5)"
done

# no task or job of ours is left before the daemons stop
[ "$(squeue --noheader | wc -l)" -eq 0 ] || fail "jobs left in the queue: $(squeue)"
cd / || exit 1
[ $fails -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "farm on Slurm: ok"
exit 0
