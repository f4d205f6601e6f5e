"""The gait view's inputs: a slider and a text box per parameter, checked against the study's
ranges; a bad entry shows a message naming the parameter, its value and the allowed range."""

from __future__ import annotations

import panel as pn
from panel.io import hold

from quadbound.errors import ParameterError
from quadbound.study.parameters import PARAMETERS

from .solve import NAMES, START

# slider ranges and steps (the text box accepts any value the parameter allows)
SLIDERS = {
    "r": (5.0, 40.0, 0.5),
    "p": (0.1, 1.2, 0.01),
    "j": (0.5, 1.5, 0.01),
    "apex_height": (1.0, 1.6, 0.01),
    "froude": (0.5, 3.0, 0.05),
    "pitch_rate": (-3.0, 3.0, 0.05),
    "leg_damping": (0.0, 0.5, 0.01),
    "coulomb": (0.0, 0.2, 0.005),
    "ground_stiffness": (10.0, 1000.0, 10.0),
    "ground_time_constant": (0.0, 0.05, 0.001),
}


LABELS = {
    "r": "r",
    "p": "p",
    "j": "j",
    "apex_height": "y*",
    "froude": "Fr",
    "pitch_rate": "θ'*",
    "leg_damping": "b*",
    "coulomb": "f_c*",
    "ground_stiffness": "r_g",
    "ground_time_constant": "τ_g*",
}


def _label(name: str) -> str:
    return f"{LABELS[name]}: {PARAMETERS[name].long_name}"


class Field:
    """One parameter: a slider and a text box that follow each other."""

    def __init__(self, name: str, value: float, on_value, on_error):
        low, high, step = SLIDERS[name]
        self.name, self._on_value, self._on_error = name, on_value, on_error
        self.slider = pn.widgets.FloatSlider(
            name=_label(name),
            start=low,
            end=high,
            step=step,
            value=value,
            css_classes=[f"qb-slider-{name}"],
            sizing_mode="stretch_width",
            format="0[.]000",
        )
        self.text = pn.widgets.TextInput(
            value=f"{value:g}", width=90, css_classes=[f"qb-text-{name}"], margin=(22, 5, 5, 5)
        )
        self.slider.param.watch(self._slid, "value")
        self.text.param.watch(self._typed, "value")
        self._quiet = False

    @property
    def value(self) -> float:
        return float(self.slider.value)

    def set(self, value: float) -> None:
        """Show ``value`` without reporting it (a gait loaded from elsewhere)."""
        self._quiet = True
        try:
            self.slider.start = min(self.slider.start, value)
            self.slider.end = max(self.slider.end, value)
            self.slider.value = value
            self.text.value = f"{value:g}"
        finally:
            self._quiet = False

    def _slid(self, event) -> None:
        if self._quiet:
            return
        with hold():  # the text box and the new gait in one message
            self._follow(event)

    def _follow(self, event) -> None:
        self._quiet = True
        try:
            self.text.value = f"{event.new:g}"
        finally:
            self._quiet = False
        self._on_value(self.name, float(event.new))

    def _typed(self, event) -> None:
        if self._quiet:
            return
        try:
            value = PARAMETERS[self.name].check(event.new.strip(), what=self.name)
        except ParameterError as exc:
            self._on_error(self.name, str(exc))
            return
        if value == self.value:
            self._on_value(self.name, value)  # clears an error shown for this field
            return
        self.set(value)
        self._on_value(self.name, value)

    def layout(self):
        return pn.Row(self.slider, self.text, sizing_mode="stretch_width")


class Inputs:
    """All fields of the gait view; ``on_change(values)`` runs on every accepted change."""

    def __init__(self, on_change, values: dict | None = None):
        self._on_change = on_change
        start = {**START, **(values or {})}
        self.fields = {n: Field(n, start[n], self._accepted, self._rejected) for n in NAMES}
        self.errors: dict[str, str] = {}
        self.message = pn.pane.Alert(
            "", alert_type="danger", visible=False, css_classes=["qb-input-error"]
        )

    def values(self) -> dict:
        return {n: f.value for n, f in self.fields.items()}

    def set(self, values: dict) -> None:
        for name, value in values.items():
            self.fields[name].set(float(value))
        self.errors.clear()
        self._show_errors()

    def _accepted(self, name: str, value: float) -> None:
        self.errors.pop(name, None)
        self._show_errors()
        self._on_change(self.values())

    def _rejected(self, name: str, message: str) -> None:
        self.errors[name] = message
        self._show_errors()

    def _show_errors(self) -> None:
        text = "  \n".join(f"input not used: {m}" for m in self.errors.values())
        self.message.object = text
        self.message.visible = bool(text)

    def layout(self):
        shape = [self.fields[n].layout() for n in ("r", "p", "j")]
        gait = [self.fields[n].layout() for n in ("apex_height", "froude", "pitch_rate")]
        loss = [self.fields[n].layout() for n in NAMES[6:]]
        return pn.Column(
            "### Shape",
            *shape,
            "### Apex targets",
            *gait,
            "### Losses",
            *loss,
            self.message,
            sizing_mode="stretch_width",
        )
