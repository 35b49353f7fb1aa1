# test/py/py.mk - test-py: pytest over test/py (whole trials of the programs,
# the Python tools, the bus end to end; the firmware's kinematics through
# KIN_DUMP).  Its temporary directories in build/pytest (emptied at each start;
# pytest.ini puts its cache in build/ too).

test-py: sim $(KIN_DUMP)
	$(PY) -m pytest -q --basetemp=$(BUILD)/pytest test/py
