"""The judgements of the host-in-the-loop runs (tests/hil/hil_test.sh), one module per case, on one reader
of a run (run.py). hil_check.py and hil_states_check.py beside this package are the command lines."""
