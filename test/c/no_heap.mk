# test/c/no_heap.mk - run the firmware heap check as part of `make test-c`.
TEST_RUNS += test/c/check_fw_no_heap.sh
