"""The hand-written C firmware (HALs, control loop, equivalence harness, Makefiles): package data of hevo,
installed as hevo.firmware, so that `hevo export` builds and verifies the generated C outside a checkout."""
