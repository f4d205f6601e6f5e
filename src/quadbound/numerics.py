"""Compiler settings shared by the compiled kernels."""

# LLVM fast-math flags that keep IEEE NaN and infinity semantics (no "nnan"/"ninf"), so that the
# kernels' finiteness checks stay meaningful: contraction to FMA, reassociation, reciprocals.
FAST = {"contract", "reassoc", "arcp", "nsz", "afn"}
