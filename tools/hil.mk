# tools/hil.mk - hil: hardware in the loop, ./hyq_ctrl and ./hyq_sim as two
# processes over a real vcan (inside the project's VM when the kernel has no
# CAN: tools/vcan_vm.sh), checked by hyqtools.hil_check (docs/hil.md).

.PHONY: hil
hil: sim
	tools/hil.sh
