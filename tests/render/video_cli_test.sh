#!/usr/bin/env bash
# `caerl eval --video` and `caerl rollout --video` with the real binary: an evaluation episode
# decodes to its reset frame plus one frame per step at the env's rate; bad input is refused
# before any work and leaves no file; Ctrl-C while encoding leaves no file; without ffmpeg the
# evaluation's numbers are still printed and the error names the package.
# usage: video_cli_test.sh CAERL_BIN WORKDIR
set -euo pipefail
caerl=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
work=$2
rm -rf "$work"
mkdir -p "$work"
cd "$work"
REFUSE_TIMEOUT=60
# shellcheck source=../support/cli_helpers.sh
source "$here/../support/cli_helpers.sh"
no_video_files() { ! compgen -G "*.mp4*" > /dev/null || { ls -la; fail "a video file was left behind ($*)"; }; }
frames() { ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$1"; }
rate() { ffprobe -v error -select_streams v:0 -show_entries stream=avg_frame_rate -of csv=p=0 "$1"; }

cat > run.yaml <<'YAML'
experiment: video
env: {id: Pendulum-v1, obs: position}
algo: {name: fw_td3}
train: {total_steps: 300, start_steps: 100, batch_size: 16, checkpoint_every: 300, log_every: 100}
eval: {every: 300, episodes: 1}
YAML
"$caerl" train run.yaml --out r --quiet

# 1. one evaluation episode (Pendulum-v1: 200 steps): 201 frames at 30 frames/s, the numbers printed
"$caerl" eval r --video ep.mp4 > out.txt
grep -q "over 1 episodes (mean length 200.0)" out.txt || { cat out.txt; fail "eval numbers"; }
grep -q "wrote ep.mp4: 201 frames of 500x500 at 30 frames/s" out.txt || { cat out.txt; fail "video line"; }
[[ $(frames ep.mp4) == 201 ]] || fail "ep.mp4 has $(frames ep.mp4) frames, expected 201"
[[ $(rate ep.mp4) == 30/1 ]] || fail "ep.mp4 at $(rate ep.mp4) frames/s"
# two episodes go into one file, one after the other; size and rate as asked
"$caerl" eval r --video two.mp4 --episodes 2 --size 160x120 --fps 20 > out.txt
[[ $(frames two.mp4) == 402 ]] || fail "two.mp4 has $(frames two.mp4) frames, expected 402"
[[ $(rate two.mp4) == 20/1 ]] || fail "two.mp4 at $(rate two.mp4) frames/s"
rm -f ep.mp4 two.mp4

# 2. rollout --video: Hopper-v4 with the zero policy for 50 steps: 51 frames at 125 frames/s
"$caerl" rollout --env Hopper-v4 --policy zero --steps 50 --video h.mp4 --size 96x96 > out.txt
[[ $(frames h.mp4) == 51 ]] || fail "h.mp4 has $(frames h.mp4) frames, expected 51"
[[ $(rate h.mp4) == 125/1 ]] || fail "h.mp4 at $(rate h.mp4) frames/s"
rm -f h.mp4

# 3. bad input: refused, nothing left on disk
refuses "camera 'side': the model has no such camera \(cameras: free, track\)" \
  "$caerl" rollout --env Hopper-v4 --policy zero --video x.mp4 --camera side
no_video_files "unknown camera"
refuses "--size: '0x480': expected WxH, each side 1..4096 pixels" "$caerl" eval r --video x.mp4 --size 0x480
refuses "--size: '480x5000': expected WxH" "$caerl" eval r --video x.mp4 --size 480x5000
refuses "--size: 'big': expected WxH" "$caerl" eval r --video x.mp4 --size big
refuses "no/dir/x.mp4: cannot write the video \(No such file or directory\)" "$caerl" eval r --video no/dir/x.mp4
mkdir ro && chmod 555 ro
if [[ $(id -u) -ne 0 ]]; then
  refuses "ro/x.mp4: cannot write the video \(Permission denied\)" "$caerl" eval r --video ro/x.mp4
fi
refuses "ro: is a directory" "$caerl" eval r --video ro
mkdir -p fresh && cp r/config.yaml fresh/
refuses "fresh: the run has no checkpoint yet" "$caerl" eval fresh --video x.mp4
refuses "--size requires --video" "$caerl" eval r --size 96x96
refuses "--video excludes --attention|--attention excludes --video" "$caerl" eval r --video x.mp4 --attention a.png
no_video_files "bad input"

# 4. Ctrl-C while encoding: the command fails, saying so, and leaves no file. (A background job
#    of a script starts with SIGINT ignored, which caerl keeps, as for nohup: the wrapper gives it
#    the default disposition a terminal's foreground command has.)
sigint_default='import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execv(sys.argv[1], sys.argv[1:])'
python3 -c "$sigint_default" "$caerl" rollout --env Hopper-v4 --policy random --steps 100000 --episodes 1000 --video long.mp4 \
  > out.txt 2> err.txt &
pid=$!
for _ in $(seq 100); do [[ -e long.mp4.partial ]] && break; sleep 0.1; done
sleep 1
kill -INT $pid
( sleep 60; kill -KILL $pid 2> /dev/null ) &
watchdog=$!
set +e
wait $pid
rc=$?
set -e
kill $watchdog 2> /dev/null || true
[[ $rc -ne 137 ]] || fail "Ctrl-C did not stop the recording within 60 s"
[[ $rc -ne 0 ]] || fail "an interrupted video exited 0"
grep -q "long.mp4: interrupted; no video written" err.txt || { cat err.txt; fail "interrupt message"; }
no_video_files "Ctrl-C"
pgrep -f "ffmpeg.*long.mp4" > /dev/null && fail "ffmpeg outlived the interrupted command"

# 5. no ffmpeg on PATH: the evaluation still prints its numbers, the error names the package
set +e
env PATH=/nonexistent "$caerl" eval r --video x.mp4 > out.txt 2> err.txt
rc=$?
set -e
[[ $rc -ne 0 ]] || fail "a missing ffmpeg went unreported"
grep -q "over 1 episodes" out.txt || { cat out.txt err.txt; fail "numbers missing without ffmpeg"; }
grep -q "x.mp4: no video: video encoding needs ffmpeg .*install the Debian package ffmpeg" err.txt ||
  { cat err.txt; fail "missing-ffmpeg message"; }
no_video_files "no ffmpeg"
echo "video CLI: all checks passed"
