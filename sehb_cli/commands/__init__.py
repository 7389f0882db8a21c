"""The commands of ``sehb``, one module each: options, one engine call, the view (see
:mod:`sehb_cli.commands.frame`). A new command is a module here, a view in :mod:`sehb_cli.views`
and its engine; :mod:`sehb_cli.cli` registers it."""
