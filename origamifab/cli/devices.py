"""`origamifab devices`: the serial ports this computer has, and the simulated devices."""

from __future__ import annotations

import click


@click.command("devices")
def command() -> None:
    """List serial ports (for --device) and the simulated machines."""
    from serial.tools import list_ports

    from ..drivers.sim import URLS

    ports = sorted(list_ports.comports(), key=lambda p: p.device)
    if ports:
        click.echo("serial ports:")
        for p in ports:
            extra = f" (USB {p.vid:04x}:{p.pid:04x})" if p.vid is not None and p.pid is not None else ""
            click.echo(f"  {p.device:<20} {p.description or ''}{extra}")
    else:
        click.echo("serial ports: none found")
    click.echo("simulated devices (no hardware needed; add ?speed=100 to run faster):")
    for url, what in URLS.items():
        click.echo(f"  {url:<20} {what}")
    click.echo("also: socket://HOST:PORT (network controllers), rfc2217://HOST:PORT, "
               "usb:// (Silhouette over USB, needs the 'usb' extra)")
