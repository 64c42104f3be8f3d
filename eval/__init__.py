"""The ifc-bench command: record demonstrations, fit the learners, reproduce the paper."""
