"""The ``hydftc`` console script: one module per command over shared argument validators.

Commands::

    hydftc run CONFIG --controller NAME [--backend compiled|python] [--json PATH] [--out DIR]
               [--set K=V ...]
    hydftc compare CONFIG [--controllers proposed,bc2,bca] [--jobs N] [--backend B]
                   [--json PATH] [--out DIR] [--set K=V ...]
    hydftc reproduce CONFIG [--out docs/reproduction.md] [--json PATH] [--jobs N] [--set K=V ...]
    hydftc plot RECORD... --out DIR [--formats png,pdf]
    hydftc figures CONFIG --out DIR [--controllers A,B] [--formats png] [--jobs N] [--set K=V ...]
    hydftc sweep STUDY --out DIR [--scheduler ADDRESS] [--jobs N] [--backend B] [--dry-run]
    hydftc report DIR [--out DIR/report] [--rmse-limit DEG]
    hydftc cache [--clear]
    hydftc replay RECORD... [--html OUT.html]
    hydftc calibrate CONFIG [--runs N] [--margin X] [--seed S] [--out FILE]
    hydftc convergence CONFIG [--out MD] [--json FILE] [--jobs N]
    hydftc isolability ROBOT [--config CONFIG] [--unknown-load] [--out FILE]

The parser, its error handling and the exit codes are in `hydftc.cli.app`, the validators
shared by the commands in `hydftc.cli.args`, each command in its module (`hydftc.cli.run`,
`hydftc.cli.compare`, ...). No study logic lives here: the commands parse, call
`hydftc.studies` (e.g. `hydftc.studies.comparison`) and the lower layers, and print. May
import every layer.
"""

from hydftc.cli.app import entry_point, main

__all__ = ["entry_point", "main"]
