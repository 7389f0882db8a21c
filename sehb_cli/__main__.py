try:  # Ctrl-C while the command line loads: one line, exit 130 (sehb_cli.cli says it from here on)
    from sehb_cli.cli import main
except (KeyboardInterrupt, RuntimeError) as exc:  # pragma: no cover - driven by a subprocess test
    if not isinstance(exc, KeyboardInterrupt) and not isinstance(exc.__cause__, KeyboardInterrupt):
        raise  # a RuntimeError that is no interrupt (Python 3.11 wraps one raised in __set_name__)
    import sys

    sys.stderr.write("error: interrupted (Ctrl-C)\n")
    exec("pass", {})  # see sehb_cli.cli.forget_caught_interrupt
    raise SystemExit(130) from None

main()
