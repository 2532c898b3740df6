"""``hil-bench regress BASE NEW``: HIL regression for a software change (docs/regress.md).

Two campaigns of the same runs, one per version of the ST and its parameters, and the diff:
:mod:`~hil_bench.regress.versions` reads a version, :mod:`~hil_bench.regress.change` says
what differs in it, :mod:`~hil_bench.regress.runs` plans and runs the runs by the hash of
their inputs, :mod:`~hil_bench.regress.behaviour` compares their PLC outputs bit for bit,
:mod:`~hil_bench.regress.outcome` their verdicts, metrics and PLC cost,
:mod:`~hil_bench.regress.capability` each version's capability, and
:mod:`~hil_bench.regress.page` and :mod:`~hil_bench.regress.checks` write regress.html and
the JUnit cases; :mod:`~hil_bench.regress.command` puts them together, with
:mod:`~hil_bench.regress.beside` working in this process while the workers run.
"""
