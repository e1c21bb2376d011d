"""The native master (issue 13): the Gauss-Seidel closed loop of the plant FMU and the
controller FMU run in C (``harness/native/master.c``, built by ``./build.sh`` into
``harness/data/``), called once per run through ctypes (:mod:`harness.native.master`)."""
