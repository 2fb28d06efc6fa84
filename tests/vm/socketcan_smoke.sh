# Runs inside the CAN VM (tools/can-vm/run-in-vm.sh): the real Linux CAN stack carries a
# classic and an FD frame on vcan0, and candump, an independent observer, logs both.
set -e
candump -L vcan0 > /out/candump.log &
dump=$!
sleep 0.3
cansend vcan0 123#DEADBEEF
cansend vcan0 '1F334455#1122334455667788'
cansend vcan0 '456##1.00112233445566778899AABBCCDDEEFF'
sleep 0.3
kill $dump
cat /out/candump.log
grep -q ' vcan0 123#DEADBEEF$' /out/candump.log
grep -q ' vcan0 1F334455#1122334455667788$' /out/candump.log
# FD: the flags nibble has BRS (1); kernels since 6.x also set FDF (4)
grep -qE ' vcan0 456##[13579BDF]00112233445566778899AABBCCDDEEFF$' /out/candump.log
echo "socketcan smoke: 3 frames seen by candump"
