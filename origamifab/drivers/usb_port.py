"""usb:// for Silhouette cutters: USB bulk transfers through pyusb, behind a pyserial-like port.

Place in the pipeline: a transport of the `send` stage (transport.open_port) for machines that
speak GP-GL over USB rather than serial. URL forms: usb:// (the first Silhouette found, vendor
0x0b4d), usb://0b4d:113a (vendor:product). Endpoints 0x01 out and 0x82 in. pyusb is optional:
install the extra with  pip install 'origamifab[usb]'.
"""

from __future__ import annotations

import time
import urllib.parse
from typing import Any

from ..errors import DeviceError, UserError

SILHOUETTE_VENDOR = 0x0B4D
EP_OUT = 0x01
EP_IN = 0x82


class UsbPort:
    """The part of pyserial's port API the streamers use, over a USB bulk pair."""

    def __init__(self, dev, timeout: float, ep_out: int = EP_OUT, ep_in: int = EP_IN):
        self.dev = dev
        self.ep_out, self.ep_in = ep_out, ep_in
        self.timeout = timeout
        self.pending = bytearray()
        self.name = f"usb://{dev.idVendor:04x}:{dev.idProduct:04x}"

    @classmethod
    def open_url(cls, url: str, timeout: float, profile: Any = None) -> "UsbPort":
        """Open the device: `profile` is the machine's [usb] block (ids and endpoints), if any."""
        try:
            import usb.core  # type: ignore[import-not-found]
        except ImportError:
            raise UserError("usb:// needs pyusb: install it with  pip install 'origamifab[usb]'") from None
        host = urllib.parse.urlsplit(url).netloc
        query: dict[str, int] = {"idVendor": SILHOUETTE_VENDOR}
        if profile is not None:
            query = {"idVendor": profile.vendor_id, "idProduct": profile.product_id}
        if host:
            try:
                vendor, _, product = host.partition(":")
                query = {"idVendor": int(vendor, 16)}  # the URL's address wins over the profile's
                if product:
                    query["idProduct"] = int(product, 16)
            except ValueError:
                raise UserError(f"bad USB address {host!r}: use usb://VENDOR:PRODUCT in hex, e.g. usb://0b4d:113a") from None
        try:
            dev = usb.core.find(**query)
        except usb.core.NoBackendError:
            raise DeviceError("pyusb found no USB backend; install libusb-1.0 (Debian: apt install libusb-1.0-0)") from None
        if dev is None:
            raise DeviceError(f"no USB device {query['idVendor']:04x}:{query.get('idProduct', 0):04x} found; "
                              f"is the cutter on and plugged in? On Linux you may need a udev rule to use it")
        try:
            if dev.is_kernel_driver_active(0):
                dev.detach_kernel_driver(0)
        except (NotImplementedError, usb.core.USBError):
            pass
        try:
            dev.set_configuration()
        except usb.core.USBError as exc:
            raise DeviceError(f"cannot use the USB device ({exc}); check permissions (udev rule) and that no other program holds it") from None
        if profile is not None:
            return cls(dev, timeout, profile.endpoint_out, profile.endpoint_in)
        return cls(dev, timeout)

    def write(self, data: bytes) -> int:
        import usb.core  # type: ignore[import-not-found]

        try:
            return int(self.dev.write(self.ep_out, bytes(data), timeout=int(max(self.timeout, 1.0) * 10000)))
        except usb.core.USBError as exc:
            raise OSError(f"USB write failed: {exc}") from None

    def _poll(self, wait: float) -> None:
        import usb.core  # type: ignore[import-not-found]

        try:
            data = self.dev.read(self.ep_in, 64, timeout=max(int(wait * 1000), 1))
            self.pending += bytes(data)
        except usb.core.USBTimeoutError:
            pass
        except usb.core.USBError as exc:
            if "timed out" not in str(exc).lower():
                raise OSError(f"USB read failed: {exc}") from None

    @property
    def in_waiting(self) -> int:
        if not self.pending:
            self._poll(0.001)
        return len(self.pending)

    def read(self, size: int = 1) -> bytes:
        deadline = time.monotonic() + (self.timeout or 0)
        while len(self.pending) < size and time.monotonic() < deadline:
            self._poll(deadline - time.monotonic())
        out = bytes(self.pending[:size])
        del self.pending[:size]
        return out

    def reset_input_buffer(self) -> None:
        self.pending.clear()

    def close(self) -> None:
        import usb.util  # type: ignore[import-not-found]

        usb.util.dispose_resources(self.dev)
