"""What the report plots share: log-log axes with labels, a grid and a legend."""


def style_log_axes(ax, xlabel, ylabel, fontsize=8, legend_fontsize=7):
    """Log scales on both axes, the labels, a light grid, and a legend when there are lines."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel, fontsize=fontsize)
    ax.set_ylabel(ylabel, fontsize=fontsize)
    ax.grid(True, which="both", alpha=0.3)
    if ax.lines:
        ax.legend(fontsize=legend_fontsize)


def finish(fig, title, output, fmt, dpi):
    """The figure's title, a tight layout, and the file in `fmt` (png or svg)."""
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(output, format=fmt, dpi=dpi)


def command_line(main, doc, argv):
    """Runs main(csv, output, format) from argv, or exits with the usage in `doc`."""
    if len(argv) != 4 or argv[3] not in ("png", "svg"):
        raise SystemExit(doc)
    main(argv[1], argv[2], argv[3])
