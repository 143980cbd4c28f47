"""Compiler options shared by every kernel.

fastmath without `nnan`/`ninf`: lets LLVM contract and reassociate arithmetic (the kernels stay deterministic
for a given build and input, independent of threads) while NaN tests still work.
"""

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
