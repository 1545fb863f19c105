"""Entry point of the ``marineopt`` command.

Commands are loaded lazily (one module each in ``marineopt/cli/``) so that
``marineopt spectrum`` does not pay for importing PyVista or the renderer.
"""

from __future__ import annotations

import importlib

import click

from marineopt import __version__

#: command name -> (module in marineopt.cli, attribute, one-line help)
COMMANDS: dict[str, tuple[str, str, str]] = {
    "spectrum": ("spectrum", "spectrum", "Wave spectrum and its statistics (JONSWAP, PM)."),
    "foam": ("foam", "foam", "Whitecap coverage per parameterisation."),
    "fresnel": ("fresnel", "fresnel", "Fresnel reflectance and transmittance table."),
    "params": ("params", "params", "Water optical parameters Kd, a, b, bb, c per type."),
    "surface": ("surface", "surface", "Synthesise an FFT ocean surface; statistics vs theory."),
    "mesh": ("mesh", "mesh", "Export the ocean surface as a mesh (VTK, PLY, OBJ, STL, GLB)."),
    "sun": ("sun", "sun", "Sun position and spectral radiance."),
    "sky": ("sky", "sky", "Render the Preetham sky to an image; zenith values."),
    "render": ("render", "render", "Render a scene or preset to an image."),
    "presets": ("render", "presets", "List the built-in scene presets."),
    "figures": ("figures", "figures", "Render the paper's figures as captioned contact sheets."),
    "sweep": ("sweep", "sweep", "Evaluate a scene over axes of scene fields: table, plots."),
    "validate": ("validate", "validate", "Check the physics against published tables; write a report."),
}


class LazyGroup(click.Group):
    """A click group whose subcommands are imported on first use."""

    def list_commands(self, ctx):
        return sorted(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        module, attr, _ = COMMANDS[name]
        mod = importlib.import_module(f"marineopt.cli.{module}")
        return getattr(mod, attr)

    def invoke(self, ctx):
        """Run the subcommand; a bad value or combination is one ``Error:`` line, exit 2.

        Only the command line's syntax errors (an unknown option, an option or argument
        missing or given wrongly) keep click's ``Usage:``/``Try --help`` lines: there the
        usage is the help wanted. A bad value (click's :class:`~click.BadParameter`) and the
        commands' own checks of option combinations are one line (issue 14).
        """
        from marineopt.cli._common import OneLineError, one_line_parameter_error

        try:
            return super().invoke(ctx)
        except (click.NoSuchOption, click.BadOptionUsage, click.BadArgumentUsage,
                click.MissingParameter):
            raise
        except click.BadParameter as exc:
            raise one_line_parameter_error(exc) from None
        except click.UsageError as exc:
            raise OneLineError(exc.message) from None

    def format_commands(self, ctx, formatter):
        rows = [(name, COMMANDS[name][2]) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="marineopt")
def main() -> None:
    """marineopt: render and validate natural waters (Premoze & Ashikhmin).

    SI units throughout, wavelengths in nm, angles in degrees.
    """


if __name__ == "__main__":  # pragma: no cover
    main()
