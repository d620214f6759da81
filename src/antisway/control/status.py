"""The controllers' status bits, defined once: the drive's controller reports all of them,
the batch simulation's the readings' and the MPC's."""

__all__ = ["RUNTIME_STATUS"]

#: Status bits of the runtime controller, name -> bit (0: all well).
RUNTIME_STATUS = {"ok": 0, "sway_lost": 1, "trolley_invalid": 2, "rope_invalid": 4,
                  "sway_invalid": 8, "rope_jump": 32, "trolley_frozen": 64,
                  "target_rejected": 128, "hoist_rejected": 256, "stopping": 512,
                  "limits_changed": 1024, "limits_rejected": 2048, "limited": 4096,
                  "arrived": 8192, "fault_stop": 16384, "engaged": 32768,
                  "acting": 65536, "mpc_fallback": 16}
