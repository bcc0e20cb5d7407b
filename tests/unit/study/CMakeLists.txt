# study tests: see tests/unit/triaxial for the runner checks
