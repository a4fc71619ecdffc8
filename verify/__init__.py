"""Final verification: the finished trajectory resampled at controller rate and re-checked."""

from verify.check import VerificationReport, verify_trajectory
from verify.options import VerifyOptions

__all__ = ["VerificationReport", "VerifyOptions", "verify_trajectory"]
