# test/verify/verify.mk - static verification of the firmware (docs/verification.md):
# MISRA C:2012 with cppcheck's misra addon, Frama-C's WP proofs of the small
# pure functions and EVA's run-time error analysis of the control tick.
# Adds misra and prove to VERIFY_TARGETS (make verify).

## Verification                            (docs/verification.md; make verify runs VERIFY_TARGETS)
##   make misra         MISRA C:2012 of firmware/ (cppcheck 2.22, its misra addon): fails on any
##                      finding not deviated in docs/misra.md          ~40 s cold, ~2 s cached
##   make misra-table   regenerate docs/misra_checkers.md (the guidelines the tool checks)
.PHONY: misra misra-table
misra: $(VENV)/.ok | $(FW_GEN_HDR)
	$(PY) test/verify/misra_check.py --out $(BUILD)/misra --json $(BUILD)/misra.json
misra-table: $(VENV)/.ok
	$(PY) test/verify/misra_check.py --table docs/misra_checkers.md

VERIFY_TARGETS += misra

##   make prove         Frama-C: WP proofs of the small pure functions' ACSL contracts, then EVA
##                      of hyq_ctrl_step (fails on a goal not proved or an alarm not explained in
##                      test/verify/eva_alarms.txt)        ~11 min at load 7-8 (2 cores)
##   make prove-wp      the WP proofs alone                            ~8 min at that load
.PHONY: prove prove-wp
prove: | $(FW_GEN_HDR) $(CAN_GEN)/.ok $(BUILD)/.test-deps-ok
	test/verify/prove.sh $(BUILD)/prove
prove-wp: | $(FW_GEN_HDR) $(CAN_GEN)/.ok $(BUILD)/.test-deps-ok
	test/verify/prove.sh --wp-only $(BUILD)/prove

VERIFY_TARGETS += prove
