# Runs inside the CAN VM (tools/can-vm/run-in-vm.sh; busybox sh): ltp-joint-sim (the simulated
# 7-joint arm with the firmware on every joint) and ltpd on vcan0, candump -L logging the bus as
# an independent observer. Steps, each checked:
#   1. ltpd comes up, checks every board's parameter block against the robot config's design,
#      writes the ones that differ and reads them back (`ltp params`: 7 verified) before it
#      arms; `ltp mode active` is confirmed by every joint;
#   2. teach: the simulated hand pushes the flange for about 1 s and lets go; the arm comes to
#      rest (admittance with a torque deadband); the recording is saved;
#   3. `ltp replay` is refused (the arm is far from the taught start); `--approach` replays, and
#      the plant's true joint positions end within TOL_RAD of the taught end point (after
#      SETTLE_S of hold at the end: the host's settling offset, coordinator.hpp);
#   3b. `ltp identify friction` measures joint 1 through ltpd and writes a copy of the config;
#   3c. `ltp identify gravity` finds no payload on the bare arm and leaves the config alone;
#   4. a joint stops answering: safe stop, reported; it comes back: still stopped, modes refused,
#      until `ltp rearm`; random states on joint 3's identifier stop the arm, spoofed "all
#      joints off" commands (old form, bad CRC, random) are refused by the boards and the arm
#      holds; it moves less than the tolerance each time (FIGURE lines);
#   5. kill -9 of ltpd mid-recording: the client says it is not running, a new ltpd starts on the
#      stale socket, finds every board already running its block (nothing written), the file
#      opens and lost at most 100 ms;
#   6. a board that corrupts the block it stores (joint 4 flips a bit of kp_nm_rad from SIGHUP
#      on): after `ltp params push 4` ltpd's read-back names the joint and the field, and the
#      rearm is refused with the same words;
#   7. candump's log holds the expected identifiers at the expected rates (measured during the
#      replay of step 3; otherwise it logs the low-rate identifiers only, see its start).
# Lines starting with FIGURE are the measured numbers.
set -u
# Replay end point vs taught end point, every joint (plant truth). What the simulated arm can
# do: its wrist's position loop (Kp = J w^2, J5 = 0.0045 kg m^2 with the rotor, 45 Nm/rad at
# 100 rad/s) against 0.49 Nm of stiction and 0.35 Nm of Coulomb friction; once the settling
# offset breaks the joint free it slips about (Fs - Fc) / Kp = 3 mrad statically, 6 mrad
# measured natively (with its dynamics), and 0.5 to 9 mrad in four runs in the VM (host
# latency). 0.01 rad left no margin for that; 0.015 rad is the stated tolerance.
TOL_RAD=0.015
SETTLE_S=3          # arm seconds after the replay's end before the end point is measured
DEADBAND_NM=1.0     # admittance torque deadband: in the VM the estimates at rest swing up to +-0.8 Nm (natively +-0.4)
# The VM emulates the processor in software (no KVM here), about 100 times slower than the host
# for this floating-point code: the host cycle runs at 100 Hz instead of the YuMi config's
# 250 Hz, the boards at the config's 1 kHz with a 1000 ms host watchdog (the emulated VM stalls
# processes for tens to hundreds of milliseconds: ltpd's wake-up latency up to 93 ms seen in
# passing runs, 280 to 410 ms in earlier ones on a busier machine; ltpd's file requests no longer
# run in its cycle thread), ltpd declares a joint missing after 25 cycles (250 ms). The arm's time may slip behind the wall clock (ltp-joint-sim reports it);
# the script waits on the arm's own time.
RATE_HZ=100
# The hand pushes from HAND_DELAY_S to HAND_DELAY_S + 1.2 s of the arm's time. The arm's time
# now follows the wall clock (ltp-joint-sim), so the start-up (download 3.8 to 4.2 s, rearm,
# mode, settings: each `ltp` call 0.13 s of the emulated processor) must fit before it: 10 s.
HAND_DELAY_S=10
# The YuMi config with the board tuning this slow machine needs (boards' position loop at
# 100 rad/s, their host watchdog at 1000 ms: see below), as a user would write it; ltpd
# downloads it to the boards. ltp-joint-sim's boards start from the same config with an older
# tuning (--pd-bandwidth 80, as boards whose flash holds an earlier download), so the first
# ltpd has to write every block, and a restarted one finds them all in place.
M=/tmp/yumi_vm.yaml
sed -e 's#^urdf: .*#urdf: /test/models/yumi_arm/yumi_arm.urdf#' -e 's#^board: {#board: {pd_bandwidth_rad_s: 100, watchdog_ms: 1000, #' \
  /test/models/yumi_arm/yumi_arm.yaml > $M
grep -q "^board: {pd_bandwidth_rad_s: 100, watchdog_ms: 1000, " $M || { echo "FAIL: the VM robot config has no board tuning"; exit 1; }
P=/test/daemon_plant.yaml
S=/tmp/ltpd.sock
D=/tmp/demos
mkdir -p $D
fail() { echo "FAIL: $*"; echo "fault reports and mode commands on the bus:"; cat /tmp/candump*.log | grep -E ' vcan0 0[14]' | head -n 20; [ -f /out/ltpd.err ] && tail -n 20 /out/ltpd.err; [ -n "${SIM:-}" ] && kill $SIM 2>/dev/null && sleep 1; [ -f /out/jointsim.err ] && tail -n 8 /out/jointsim.err; exit 1; }
now() { cut -d' ' -f1 /proc/uptime; }
# ltpx STATUS ARGS...: runs ltp, requires the exit status, keeps the output in $OUT
ltpx() {
  want=$1; shift
  OUT=$(ltp "$@" --socket $S 2>&1); got=$?
  [ "$got" = "$want" ] || fail "ltp $* exited $got (wanted $want): $OUT"
}
# One `ltp status` costs about 130 ms of the emulated processor (a dynamically linked C++
# program started: measured 19 Dec, 10 in 1.28 s), the one the simulated arm needs to keep up
# with the wall clock: polled every 0.1 s it took more than half of it, and the arm fell behind
# (see ltp-joint-sim). So the waits poll every 0.5 s, on the uptime clock.
wait_for() {  # wait_for SECONDS PATTERN: until `ltp status` matches
  until_s=$(awk -v a=$(now) -v d=$1 'BEGIN{print a + d}')
  while awk -v a=$(now) -v b=$until_s 'BEGIN{exit !(a < b)}'; do
    if ltp status --socket $S 2>/dev/null | grep -q -- "$2"; then return 0; fi
    sleep 0.5
  done
  fail "status never showed '$2' within $1 s: $(ltp status --socket $S 2>&1)"
}
arm_time() {  # the simulated arm's time [s] (ltp-joint-sim prints it on SIGUSR2)
  kill -USR2 $SIM; sleep 0.1
  grep '^q_rad' /out/jointsim.out | tail -n 1 | awk '{print $2}'
}
arm_time_after() {  # yes when the simulated arm's time is past $1 seconds
  arm_time | awk -v t=$1 '{print ($1 > t) ? "yes" : "no"}'
}
mean_q() {  # $1 readings of `ltp status`, 0.1 s apart: each joint's mean q, then "|" and the widest spread
  k=0
  while [ $k -lt $1 ]; do
    ltp status --socket $S | awk '/^joint /{printf "%s ", $7} END{print ""}'
    sleep 0.1; k=$((k + 1))
  done | awk '{for(i=1;i<=NF;i++){s[i]+=$i; if(NR==1||$i<lo[i])lo[i]=$i; if(NR==1||$i>hi[i])hi[i]=$i}; n=NF}
    END{for(i=1;i<=n;i++) printf "%.5f ", s[i]/NR; m=0; for(i=1;i<=n;i++){d=hi[i]-lo[i]; if(d>m)m=d}; printf "| %.4f", m}'
}
start_ltpd() {
  # No SCHED_FIFO here, unlike a real controller: ltpd and the simulated arm share the one
  # emulated processor, and with ltpd at FIFO priority the arm fell behind the wall clock, so
  # the host's references (integrated on the wall clock) ran faster than the arm's time; one
  # run over-sped joint 3 (3.7 rad/s) during the push and another lost joint 1 for 250 ms.
  ltpd --robot $M --interface vcan0 --socket $S --demos $D --rate $RATE_HZ --missing-after 25 --stats-every 10 \
    2>> /out/ltpd.err &
  LTPD=$!
  i=0
  until ltp status --socket $S > /dev/null 2>&1; do
    i=$((i + 1)); [ $i -lt 100 ] || fail "ltpd did not come up"
    sleep 0.1
  done
}

T0=$(now)
# candump costs about a quarter of the emulated processor at the bus's 1000 frames/s (19 Dec:
# 8.6 s of 33 s, beside 16.4 s for the simulated arm and 4.9 s for ltpd), which the arm needs
# to keep up with the wall clock. So it logs every frame only during the first 8 s of the replay
# of step 3 (the rates of step 7 are measured there, with the loop running steadily), and otherwise only the
# identifiers below 0x080 (emergency stop, fault reports, mode commands) and 0x300-0x3FF
# (parameter transfers).
candump -L vcan0,000:780,300:700 > /tmp/candump-rest.log &
DUMP=$!
# The boards' position loop at 100 rad/s instead of the simulator's 30: Kp = J w^2 with the
# wrist's small inertia (YuMi joint 5: J about 0.007 kg m^2 with the rotor) is 6 Nm/rad at
# 30 rad/s, so 0.49 Nm of stiction holds it up to 0.08 rad off, beyond the host's settling
# offset (+-0.05 rad), and a joint that breaks free slips by (stiction - Coulomb) / Kp and
# more (seen at 30 rad/s: replay end 0.019 rad off; natively at 60 rad/s 0.0074, at 100 rad/s
# 0.0058 rad after settling).
# ltpd first, as a host that waits for its boards: the simulated arm has no brakes, and joints
# that run without host data (mode off, zero current) let it fall.
start_ltpd
ltp-joint-sim --robot $M --plant $P --interface vcan0 --initial 0,-0.6,0,0.5,0,0.6,0 --hand-delay $HAND_DELAY_S --silence-on-signal 3:0.5 \
  --pd-bandwidth 80 --corrupt-block-on-signal 4 > /out/jointsim.out 2> /out/jointsim.err &
SIM=$!
# ltpd held the arm in safe stop while the joints had not answered (never-seen joints count as
# missing); once every joint answers the user re-arms, as with boards powered after the host.
wait_for 20 "joint 7 node 7 ok"
# The boards' blocks: checked, written where they differ, read back; arming waits for it.
wait_for 30 "parameters verified 7/7 failed 0"
ltpx 0 params
echo "$OUT"
[ "$(echo "$OUT" | grep -c ' verified designed_crc')" = 7 ] || fail "not every board verified: $OUT"
[ "$(grep -c 'parameters verified (CRC' /out/ltpd.err)" = 7 ] || fail "ltpd did not verify 7 blocks"
WRITTEN=$(grep -c 'parameters verified (CRC .*, written)' /out/ltpd.err)
echo "FIGURE parameter_blocks_written $WRITTEN of 7"
[ "$WRITTEN" = 7 ] || fail "ltpd wrote $WRITTEN of the 7 blocks that differed (80 rad/s on the boards, 100 in the config)"
echo "FIGURE parameter_download_s $(awk -v a=$T0 -v b=$(now) 'BEGIN{printf "%.1f", b-a}') (from the script's start, 7 joints, written and read back)"
if ltp status --socket $S | grep -q "safe_stop yes"; then ltpx 0 rearm; echo "start-up: $OUT"; fi
wait_for 10 "safe_stop no"

# 1. active lead-through, confirmed by the joints
ltpx 0 mode active
wait_for 10 "confirmed yes"
ltp status --socket $S | grep '^joint 1 '
ltpx 0 admittance torque_deadband_nm $DEADBAND_NM
ltpx 0 admittance
echo "$OUT" | awk -v d=$DEADBAND_NM '$1 == "torque_deadband_nm.7" && $2 == d {ok = 1} END {exit !ok}' || fail "deadband not set: $OUT"

# 2. teach: the hand pushes from HAND_DELAY_S to HAND_DELAY_S + 1.2 s after ltp-joint-sim started
ltpx 0 teach start
[ "$(arm_time_after $(( HAND_DELAY_S - 1 )).8)" = no ] || fail "teach started after the hand's push began (arm time > $HAND_DELAY_S s - 0.2 s)"
Q_BEFORE=$(ltp status --socket $S | awk '/^joint /{printf "%s ", $7}')
# The arm's time may slip behind the wall clock in a long stall (ltp-joint-sim): wait for the
# arm's own time (printed on SIGUSR2) to pass the push's end plus 2.8 s of coming to rest.
# Released, the arm stays where the hand left it (it used to coast on at 0.5 rad/s into a
# limit). At rest in active mode the shoulder (joint 2) hunts by about +-5 mrad in the VM
# (plant truth before the push, 18 Dec: -0.5955 to -0.6065 rad), so one reading against one
# reading 1 s later failed a 5 mrad/s check once in five runs: each side is the mean of 8
# readings, and the creep is their difference per second of arm time, held below 0.02 rad/s
# (the coasting this guards against is 25 times that).
until [ "$(arm_time_after $(( HAND_DELAY_S + 4 )).0)" = yes ]; do sleep 0.2; done
T_REST1=$(arm_time)
REST1=$(mean_q 8)
until [ "$(arm_time_after $(awk -v t=$T_REST1 'BEGIN{print t + 1.5}'))" = yes ]; do sleep 0.2; done
T_REST2=$(arm_time)
REST2=$(mean_q 8)
Q_REST1=${REST1%|*}
Q_REST2=${REST2%|*}
CREEP=$(echo "$Q_REST1|$Q_REST2|$T_REST1|$T_REST2" | awk -F'|' '{n=split($1,a," "); split($2,b," "); m=0; for(i=1;i<=n;i++){d=b[i]-a[i]; if(d<0)d=-d; if(d>m)m=d}; printf "%.4f", m / ($4 - $3)}')
echo "released, means of 8 readings at arm time $T_REST1 and $T_REST2 s: $Q_REST1 / $Q_REST2"
echo "FIGURE released_creep_max_joint_rad_per_s $CREEP"
echo "FIGURE rest_hunting_widest_spread_rad ${REST1#*| } ${REST2#*| }"
awk -v c=$CREEP 'BEGIN{exit !(c < 0.02)}' || fail "the released arm still moves: $CREEP rad/s (means over 8 readings)"
ltp status --socket $S | grep -E '^(mode|safe_stop|joint)'
# `ltp stop` ends the recording and holds position in the same request, as an operator would
# at the end of a demonstration.
ltpx 0 stop; echo "$OUT"
ltpx 0 save taught
ltpx 0 list; echo "$OUT"
Q_AFTER=$(ltp status --socket $S | awk '/^joint /{printf "%s ", $7}')
MOVED=$(echo "$Q_BEFORE|$Q_AFTER" | awk -F'|' '{n=split($1,a," "); split($2,b," "); m=0; for(i=1;i<=n;i++){d=b[i]-a[i]; if(d<0)d=-d; if(d>m)m=d}; printf "%.4f", m}')
echo "FIGURE taught_motion_max_joint_rad $MOVED"
awk -v m=$MOVED 'BEGIN{exit !(m > 0.05)}' || fail "the hand moved no joint by more than 0.05 rad ($MOVED)"
ltpx 0 export taught taught.csv
cp $D/taught.csv /out/taught.csv
END_Q=$(tail -n 1 /out/taught.csv | awk -F, '{for(i=2;i<=8;i++) printf "%s ", $i}')
echo "taught end point: $END_Q"

# 3. replay: refused far from the start, then with the approach
ltpx 1 replay taught
echo "$OUT" | grep -q -- "--approach" || fail "the refusal does not mention --approach: $OUT"
echo "refused as expected: $OUT"
candump -L vcan0 > /tmp/candump.log &
FULLDUMP=$!
ltpx 0 replay taught --approach --speed 1 --tolerance 0.002; echo "$OUT"
sleep 8  # the full log: 8 s of the replay
kill $FULLDUMP; wait $FULLDUMP 2>/dev/null
wait_for 240 "finished"  # replays of up to 111 s planned (18 Dec): the push teaches more since the arm follows better
kill -USR2 $SIM; sleep 0.3
T_END=$(grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f2)
until [ "$(arm_time_after $(awk -v t=$T_END -v s=$SETTLE_S 'BEGIN{print t + s}'))" = yes ]; do sleep 0.2; done
TRUE_Q=$(grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f3-)
ERR=$(echo "$END_Q|$TRUE_Q" | awk -F'|' '{n=split($1,a," "); split($2,b," "); m=0; for(i=1;i<=n;i++){d=b[i]-a[i]; if(d<0)d=-d; if(d>m)m=d}; printf "%.5f", m}')
echo "replay end (plant truth): $TRUE_Q"
echo "FIGURE replay_end_error_max_joint_rad $ERR (tolerance $TOL_RAD)"
awk -v e=$ERR -v t=$TOL_RAD 'BEGIN{exit !(e <= t)}' || fail "replay ended $ERR rad from the taught end point"

# 3b. one joint's friction through ltpd (issue 15): `ltp identify friction --joints 1` (no
# gravity on it), +-14.3 deg about where the replay left it, 6 speeds from 3 to 20 deg/s;
# the boards keep their designed block. The client fits what ltpd recorded; --write goes into
# a copy of the config (joint 1's friction line the only change), the config ltpd runs is
# untouched. Plant truth: Fc 1.2 Nm, viscous 0.8 Nm s/rad (daemon_plant.yaml).
ltpx 0 mode hold
wait_for 10 "mode hold requested hold confirmed yes"
cp $M /tmp/yumi_identified.yaml
M_SUM=$(md5sum < $M)
T_ID=$(now)
ltpx 0 identify friction --robot /tmp/yumi_identified.yaml --joints 1 --around-deg 14.3 --speeds 6 \
  --min-speed-deg 3 --max-speed-deg 20 --out /tmp/identify --write
echo "$OUT" | tail -n 8
[ "$(md5sum < $M)" = "$M_SUM" ] || fail "the config ltpd runs was changed"
# busybox diff writes the unified form
CHANGED=$(diff $M /tmp/yumi_identified.yaml | grep -c '^+[^+]')
[ "$CHANGED" = 1 ] || fail "identify --write changed $CHANGED lines (wanted joint 1's friction line): $(diff $M /tmp/yumi_identified.yaml)"
diff $M /tmp/yumi_identified.yaml | grep '^+[^+]' | grep -q 'friction:' || fail "the changed line is not a friction line"
cat /tmp/identify/joint-1/summary.md
FC=$(awk -F'|' '/Coulomb \(sliding\)/{gsub(/[^0-9.]/, "", $3); print $3}' /tmp/identify/joint-1/summary.md)
VIS=$(awk -F'|' '$2 ~ /^ viscous / {gsub(/[^0-9.]/, "", $3); print $3}' /tmp/identify/joint-1/summary.md)
echo "FIGURE identify_joint1_coulomb_nm $FC (plant 1.2) viscous_nms_rad $VIS (plant 0.8) in $(awk -v a=$T_ID -v b=$(now) 'BEGIN{printf "%.1f", b-a}') s"
awk -v c=$FC 'BEGIN{exit !(c > 1.2 * 0.9 && c < 1.2 * 1.1)}' || fail "identified Coulomb $FC Nm, plant 1.2"
ltp status --socket $S | grep -q "mode hold requested hold confirmed yes" || fail "the arm does not hold after the identification"
# 3c. `ltp identify gravity` through ltpd: 3 postures within +-10 deg, swept +-5.7 deg; the
# plant carries no tool, so the fit must find none and --write must leave the config as it is.
GSUM=$(md5sum < /tmp/yumi_identified.yaml)
ltpx 0 identify gravity --robot /tmp/yumi_identified.yaml --postures 3 --spread-deg 10 --out /tmp/identify-gravity --write
echo "$OUT" | grep -E '^\| (mass|payload found|tau_hat)'
grep -q '| payload found (3 sigma and 10 g) | no |' /tmp/identify-gravity/summary.md || fail "a payload was found on the bare arm: $(cat /tmp/identify-gravity/summary.md)"
[ "$(md5sum < /tmp/yumi_identified.yaml)" = "$GSUM" ] || fail "identify gravity --write changed the config without a payload"
echo "FIGURE identify_gravity_bare_mass_kg $(awk -F'|' '$2 ~ /^ mass / {print $3}' /tmp/identify-gravity/summary.md)"
ltp status --socket $S | grep -q "mode hold requested hold confirmed yes" || fail "the arm does not hold after the gravity identification"

# 4. a joint stops answering for 0.5 s
ltpx 0 mode hold
kill -USR1 $SIM
wait_for 10 "safe_stop yes missing_joint 3"
grep -q "joint 3 (CAN node 3) stopped answering" /out/ltpd.err || fail "ltpd did not report the missing joint"
sleep 1
wait_for 15 "joint 3 node 3 ok"
ltp status --socket $S | grep -q "safe_stop yes" || fail "the arm left safe stop by itself"
ltpx 1 mode active; echo "refused as expected: $OUT"
# A board that went missing may have rebooted: every block is checked again before a rearm.
wait_for 15 "parameters verified 7/7 failed 0"
ltpx 0 rearm
wait_for 10 "safe_stop no"
echo "safe stop on a missing joint, left only by rearm"

# 4b. spoofed frames on the bus (issue 13): states with random payloads on joint 3's identifier,
# then a host mode command "every joint off" from someone else; the arm holds, each time
# within the tolerance, and ltpd says why it stopped. The plant's true positions decide.
true_q() { kill -USR2 $SIM; sleep 0.2; grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f3-; }
max_move() { echo "$1|$2" | awk -F'|' '{n=split($1,a," "); split($2,b," "); m=0; for(i=1;i<=n;i++){d=b[i]-a[i]; if(d<0)d=-d; if(d>m)m=d}; printf "%.5f", m}'; }
SPOOF_TOL_RAD=0.01
ltpx 0 mode hold
wait_for 10 "mode hold requested hold confirmed yes"
sleep 1
Q_BEFORE=$(true_q)
k=0
while [ $k -lt 20 ]; do
  cansend vcan0 203##5$(hexdump -n 8 -e '8/1 "%02X"' /dev/urandom)
  usleep 10000; k=$((k + 1))
done
wait_for 5 "safe_stop yes.*implausible_joint 3"
sleep 1
Q_AFTER=$(true_q)
MOVED=$(max_move "$Q_BEFORE" "$Q_AFTER")
echo "FIGURE spoofed_random_states_max_joint_move_rad $MOVED (tolerance $SPOOF_TOL_RAD)"
grep -q "joint 3 (CAN node 3) sent an implausible state" /out/ltpd.err || fail "ltpd did not name the implausible state"
awk -v m=$MOVED -v t=$SPOOF_TOL_RAD 'BEGIN{exit !(m <= t)}' || fail "random states on 0x203 moved a joint $MOVED rad"
ltp status --socket $S | grep '^implausible_states'
wait_for 15 "parameters verified 7/7 failed 0"
ltpx 0 rearm
wait_for 10 "mode hold requested hold confirmed yes"
sleep 1
Q_BEFORE=$(true_q)
# "set_mode off, every joint" not from ltpd: in the old 3-byte form, as 5 bytes with a CRC that
# does not fit, and as random 5-byte payloads. The boards check each mode command (CRC-8 over
# the payload, the host cycle's sequence: docs/protocol.md) and take none of them.
cansend vcan0 040##5000000
cansend vcan0 040##50000000000
k=0
while [ $k -lt 20 ]; do
  cansend vcan0 040##5$(hexdump -n 5 -e '5/1 "%02X"' /dev/urandom)
  usleep 10000; k=$((k + 1))
done
sleep 1
Q_AFTER=$(true_q)
MOVED=$(max_move "$Q_BEFORE" "$Q_AFTER")
ltpx 0 status
echo "$OUT" | grep -q "safe_stop no" || fail "spoofed mode commands stopped the arm (the boards took one): $OUT"
echo "$OUT" | grep -q "mode hold requested hold confirmed yes" || fail "the joints left hold after spoofed mode commands: $OUT"
echo "FIGURE spoofed_mode_off_max_joint_move_rad $MOVED (22 spoofed mode commands, none taken: the arm held)"
awk -v m=$MOVED -v t=$SPOOF_TOL_RAD 'BEGIN{exit !(m <= t)}' || fail "spoofed mode commands let a joint move $MOVED rad"

# 5. kill -9 mid-recording
ltpx 0 mode active
wait_for 10 "mode active requested active confirmed yes"
T_START=$(now)
ltpx 0 teach start
sleep 1.5
# The daemon's own clock of the recording just before the kill: `ltp status` reports the
# seconds recorded so far, and the kill follows its answer at once.
REC_S=$(ltp status --socket $S | awk '/^teach recording/{print $6}')
T_ANSWERED=$(now)
kill -9 $LTPD
T_KILL=$(now)
[ -n "$REC_S" ] || fail "status showed no recording before the kill"
wait $LTPD 2>/dev/null
ltpx 3 status
echo "after kill -9: $OUT"
LOG_LINES=$(wc -l < /out/ltpd.err)
start_ltpd
wait_for 30 "parameters verified 7/7 failed 0"
KEPT=$(tail -n +$((LOG_LINES + 1)) /out/ltpd.err | grep -c 'parameters verified (CRC .*, already on the board)')
[ "$KEPT" = 7 ] || fail "the restarted ltpd found $KEPT of 7 blocks already on their boards"
ltpx 0 list; echo "$OUT"
# export writes by name into ltpd's export folder (here its demonstration folder), nowhere else
ltpx 2 export unsaved /out/crash.csv; echo "refused as expected: $OUT"
ltpx 0 export unsaved crash.csv
cp $D/crash.csv /out/crash.csv
ROWS=$(($(wc -l < /out/crash.csv) - 1))
# The recording's own clock: the last sample's time since teach start (cycles the loaded VM
# skipped are not samples, so the count alone would overstate the loss). Lost: the recording's
# time at the kill (its time at the status answer plus what passed until the kill) less the
# last sample that survived. The bound from the script's clock alone (from before `ltp teach
# start`) also counts the client's start-up in the emulated VM, 0.1 to 0.2 s, so it is only
# reported; the host test kill9_test holds a real ltpd to 100 ms natively.
LAST_T=$(tail -n 1 /out/crash.csv | cut -d, -f1)
LOST=$(awk -v r=$REC_S -v a=$T_ANSWERED -v b=$T_KILL -v l=$LAST_T 'BEGIN{printf "%.3f", r + (b - a) - l}')
LOOSE=$(awk -v a=$T_START -v b=$T_KILL -v l=$LAST_T 'BEGIN{printf "%.3f", (b - a) - l}')
echo "FIGURE kill9_recorded_samples $ROWS last_sample_s $LAST_T recording_s_at_kill $(awk -v r=$REC_S -v a=$T_ANSWERED -v b=$T_KILL 'BEGIN{printf "%.3f", r + b - a}')"
echo "FIGURE kill9_lost_s $LOST (with the client's start-up counted as recording time: $LOOSE)"
awk -v l=$LOST 'BEGIN{exit !(l <= 0.1)}' || fail "kill -9 lost $LOST s (> 0.1 s)"
ltpx 0 save after-crash

# 5b. kill -9 mid-replay (issue 13): the boards keep the last reference until their watchdog
# (1000 ms here) stops them; the arm must come to rest near where the replay left it, and the
# restarted ltpd must find it stopped, not report a replay or a mode the boards are not in.
if ltp status --socket $S | grep -q "safe_stop yes"; then ltpx 0 rearm; fi
wait_for 10 "safe_stop no"
ltpx 0 mode hold
wait_for 10 "mode hold requested hold confirmed yes"
ltpx 0 replay taught --approach --speed 1 --tolerance 0.002; echo "$OUT"
# Kill while the arm moves: the first status with a joint faster than 0.05 rad/s.
i=0
until ltp status --socket $S | awk '/^joint /{v=$9; if(v<0)v=-v; if(v>0.05)f=1} END{exit !f}'; do
  i=$((i + 1)); [ $i -lt 600 ] || fail "the replay never moved a joint faster than 0.05 rad/s"
  sleep 0.1
done
kill -USR2 $SIM; sleep 0.05
Q_KILL=$(grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f3-)
T_KILL_ARM=$(grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f2)
kill -9 $LTPD
wait $LTPD 2>/dev/null
# Rest: the watchdog's 1 s, then 2 s of the safe stop's damping, on the arm's own clock.
until [ "$(arm_time_after $(awk -v t=$T_KILL_ARM 'BEGIN{print t + 3.0}'))" = yes ]; do sleep 0.2; done
Q_REST=$(grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f3-)
T_REST_ARM=$(grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f2)
until [ "$(arm_time_after $(awk -v t=$T_REST_ARM 'BEGIN{print t + 1.0}'))" = yes ]; do sleep 0.2; done
Q_LATER=$(grep '^q_rad' /out/jointsim.out | tail -n 1 | cut -d' ' -f3-)
maxdiff() { echo "$1|$2" | awk -F'|' '{n=split($1,a," "); split($2,b," "); m=0; for(i=1;i<=n;i++){d=b[i]-a[i]; if(d<0)d=-d; if(d>m)m=d}; printf "%.4f", m}'; }
MOVED_AFTER_KILL=$(maxdiff "$Q_KILL" "$Q_REST")
STILL=$(maxdiff "$Q_REST" "$Q_LATER")
echo "kill -9 mid-replay at arm time $T_KILL_ARM s: $Q_KILL; at rest: $Q_REST"
echo "FIGURE kill9_replay_moved_after_kill_rad $MOVED_AFTER_KILL (worst joint, kill to 3 s later, plant truth)"
echo "FIGURE kill9_replay_creep_after_rest_rad $STILL (the next 1 s)"
awk -v m=$STILL 'BEGIN{exit !(m < 0.01)}' || fail "the arm still moved $STILL rad in the second after it came to rest"
awk -v m=$MOVED_AFTER_KILL 'BEGIN{exit !(m < 0.1)}' || fail "the arm moved $MOVED_AFTER_KILL rad after ltpd died mid-replay"
start_ltpd
wait_for 30 "parameters verified 7/7 failed 0"
ltpx 0 status; echo "restarted after kill -9 mid-replay: $(echo "$OUT" | grep -E '^(mode|safe_stop|replay)')"
echo "$OUT" | grep -q "safe_stop yes" || fail "the restarted ltpd does not show the stopped arm: $OUT"
echo "$OUT" | grep -q "^replay " && fail "the restarted ltpd reports a replay: $OUT"
echo "FIGURE kill9_replay_restart_status $(echo "$OUT" | grep '^safe_stop')"
# (Left in safe stop: step 6 needs the rearm to be what refuses.)

# 6. a board given a block keeps a different one: refused, with the joint and the field named
kill -HUP $SIM
ltpx 0 params push 4
wait_for 30 "parameters verified 6/7 failed 1"
ltpx 0 params
echo "$OUT" | grep '^joint 4 ' | grep -q 'kp_nm_rad' || fail "ltp params does not name joint 4's kp_nm_rad: $OUT"
ltpx 0 params diff
echo "$OUT" | grep -q '^joint 4: kp_nm_rad designed .* board ' || fail "ltp params diff does not show joint 4's kp_nm_rad: $OUT"
echo "$OUT" | grep -q '^joint 1: same as designed' || fail "ltp params diff does not show joint 1 as designed: $OUT"
echo "$OUT" | grep '^joint 4:' 
ltpx 1 rearm   # the restarted ltpd holds the arm in safe stop: the rearm is what must refuse
echo "$OUT" | grep -q 'joint 4' || fail "the refusal does not name joint 4: $OUT"
echo "$OUT" | grep -q 'kp_nm_rad' || fail "the refusal does not name the field kp_nm_rad: $OUT"
echo "refused as expected: $OUT"
echo "FIGURE corrupted_block_refused joint 4 field kp_nm_rad"

# 7. the bus, as candump saw it
ltp status --socket $S | grep -E '^(cycles|latency_us|work_us|frames|bus)'
# The kernel's receive-queue drops (SO_RXQ_OVFL) are counted in status, not silent.
DROPS=$(ltp status --socket $S | awk '/^bus /{for(i=1;i<=NF;i++) if($i=="rx_queue_drops") print $(i+1)}')
[ -n "$DROPS" ] || fail "status does not count the kernel's receive-queue drops"
echo "FIGURE rx_queue_drops $DROPS"
ltpx 0 shutdown
wait $LTPD
kill $SIM; wait $SIM
kill $DUMP
tail -n 3 /out/ltpd.err
cat /out/jointsim.err
awk '
  { ts = substr($1, 2, length($1) - 2); split($3, f, "#"); id = f[1]; fd = index($3, "##") > 0
    if (!(id in n)) { first[id] = ts; n[id] = 0 }
    n[id]++; last[id] = ts; if (fd) nfd[id]++ }
  END {
    for (id in n) printf "FIGURE candump id %s frames %d rate_hz %.1f fd %d\n", id, n[id], (n[id] > 1 ? (n[id] - 1) / (last[id] - first[id]) : 0), nfd[id]
  }' /tmp/candump.log | sort > /out/rates.txt
head -n 300 /tmp/candump.log > /out/candump-head.log  # the whole log is too big for the serial console
cat /out/rates.txt
rate() { awk -v id=$1 '$4 == id {print $8}' /out/rates.txt; }
SYNC=$(rate 080)
[ -n "$SYNC" ] || fail "no Sync frames (0x080) on the bus"
# ltpd runs on absolute deadlines and skips the cycles it missed (counted as deadline misses):
# in the emulated VM some are skipped, so the Sync rate may be a little below the nominal one.
awk -v r=$SYNC -v w=$RATE_HZ 'BEGIN{exit !(r > 0.8 * w && r < 1.02 * w)}' || fail "Sync at $SYNC Hz, not $RATE_HZ"
for id in 100 101 201 202 203 204 205 206 207; do
  R=$(rate $id)
  [ -n "$R" ] || fail "no frames with id $id"
  awk -v r=$R -v s=$SYNC 'BEGIN{exit !(r > 0.9 * s && r < 1.1 * s)}' || fail "id $id at $R Hz, Sync at $SYNC Hz"
done
grep -q ' 040' /out/rates.txt || fail "no mode commands (0x040) seen"
UNEXPECTED=$( (awk '$4 !~ /^(000|01[0-9A-F]|040|080|10[0-2]|20[1-7]|30[1-7]|38[1-7])$/ {print $4}' /out/rates.txt;
  awk '{split($3, f, "#"); if (f[1] !~ /^(000|01[0-9A-F]|040|30[1-7]|38[1-7])$/) print f[1]}' /tmp/candump-rest.log) | sort -u)
[ -z "$UNEXPECTED" ] || fail "unexpected identifiers on the bus: $UNEXPECTED"
NONFD=$(awk '$4 ~ /^(080|10[0-2]|20[1-7])$/ && $10 != $6 {print $4}' /out/rates.txt)
[ -z "$NONFD" ] || fail "classic frames where FD was expected: $NONFD"
echo "FIGURE vm_script_s $(awk -v a=$T0 -v b=$(now) 'BEGIN{printf "%.1f", b-a}')"
echo "daemon on vcan0: teach, save, replay, safe stop, kill -9 and the bus all as expected"
