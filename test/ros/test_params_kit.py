"""The parameter kit (aerobee_sim.interface.params.ParameterKit) on a table of its own, and the docs'
parameter tables, which are the kits' ``describe()`` (``python test/ros/test_params_kit.py``
rewrites them after a change of a table)."""
import math
import sys
from pathlib import Path

import pytest

from aerobee_sim.interface import params
from aerobee_sim.interface.params import Change, ParameterError, ParameterKit, ParamSpec

ROOT = Path(__file__).resolve().parents[2]
#: (doc, the heading the table follows, kit)
DOC_TABLES = (('docs/ros_interface.md', '## Parameters', params.SIM_NODE),
              ('docs/ros_interface.md', '### autopilot_node', params.AUTOPILOT),
              ('docs/recorder.md', '## Parameters', params.RECORDER))


def _cross(values):
    if values['low'] > values['high']:
        raise ParameterError('high', 'must not be below low')


KIT = ParameterKit((
    ParamSpec('low', 'double', 0.0, 'Low end [m]', (-10.0, 10.0)),
    ParamSpec('high', 'double', 1.0, 'High end [m]', (-10.0, 10.0)),
    ParamSpec('count', 'integer', 3, 'How many', (1, 5), Change.READ_ONLY),
    ParamSpec('mode', 'string', 'a', 'Mode', check=params.one_of('a', 'b')),
    ParamSpec('unset', 'double', math.nan, 'NaN = unset'),
), cross_check=_cross, nan_means_unset=('unset',))


@pytest.mark.parametrize('values, name', [
    ({'low': 'x'}, 'low'),                       # type
    ({'count': 2.0}, 'count'),                   # a float for an integer
    ({'low': math.nan}, 'low'),                  # finite unless NaN means unset
    ({'unset': math.inf}, 'unset'),
    ({'count': 6}, 'count'),                     # range, inclusive
    ({'low': -10.5}, 'low'),
    ({'mode': 'c'}, 'mode'),                     # the spec's own check
    ({'low': 2.0}, 'high'),                      # cross-check, after every value passed
    ({'hihg': 2.0}, 'hihg'),                     # unknown name, with the nearest known one
])
def test_kit_check_names_the_parameter(values, name):
    with pytest.raises(ParameterError) as info:
        KIT.check(values)
    assert info.value.name == name and str(info.value).startswith(f"parameter '{name}': ")
    if name == 'hihg':
        assert 'did you mean high?' in info.value.reason


def test_kit_check_gives_defaults_attributes_and_the_range_ends():
    values = KIT.check({'low': -10.0, 'high': 10.0, 'count': 5, 'mode': 'b'})
    assert values.high == 10.0 and values['count'] == 5 and math.isnan(values.unset)
    assert KIT.check({'low': 1}).low == 1.0          # an int for a double, as a float
    with pytest.raises(AttributeError):
        _ = values.nothing


def test_kit_describe_is_one_row_per_parameter_in_table_order():
    rows = KIT.describe().splitlines()
    assert rows[0] == '| name | type | default | range | change | description |'
    assert rows[2] == '| `low` | double | `0.0` | [-10, 10] | any time | Low end [m] |'
    assert rows[4] == '| `count` | integer | `3` | [1, 5] | read only | How many |'
    assert rows[6] == '| `unset` | double | `.nan` |  | any time | NaN = unset |'
    assert len(rows) == 2 + len(KIT.specs)


def test_recorder_flush_period_check_is_its_documented_range():
    """The range in the descriptor (and the docs) is the range checked: 0.05 and 1.0 pass."""
    spec = params.RECORDER.by_name['flush_period_s']
    assert spec.value_range == (0.05, 1.0)
    for ok in (0.05, 1.0):
        assert params.RECORDER.check({'flush_period_s': ok}).flush_period_s == ok
    for bad in (0.04, 1.01):
        with pytest.raises(ParameterError) as info:
            params.RECORDER.check({'flush_period_s': bad})
        assert info.value.name == 'flush_period_s'


@pytest.mark.parametrize('overrides, name', [({'elevation_deg': 0.5}, 'elevation_deg'),
                                             ({'spin_mode': 'wobbly'}, 'spin_mode'),
                                             ({'latitude_deg': 95.0}, 'latitude_deg')])
def test_core_refusal_of_an_override_carries_the_key(overrides, name):
    """The core's ConfigError carries its key ('launch.elevation_deg'): the parameter named is
    that key's, whatever the message says."""
    from aerobee_sim.config import ConfigError, load_scenario
    scenario = load_scenario(params.validate({}).scenario_path)
    with pytest.raises(ConfigError) as core:
        scenario.with_overrides(**overrides)
    assert core.value.key.rpartition('.')[2] == name
    with pytest.raises(ParameterError) as info:
        params.build_scenario(params.validate(overrides))
    assert info.value.name == name


def _table_span(text: str, heading: str) -> tuple[int, int]:
    start = text.index('| name |', text.index(heading + '\n'))
    end = start
    while end < len(text) and text.startswith('|', end):
        end = text.index('\n', end) + 1
    return start, end


@pytest.mark.parametrize('doc, heading, kit', DOC_TABLES,
                         ids=[f'{d}:{h}' for d, h, _ in DOC_TABLES])
def test_docs_parameter_tables_are_the_kits_describe(doc, heading, kit):
    text = (ROOT / doc).read_text()
    start, end = _table_span(text, heading)
    assert text[start:end] == kit.describe(), (
        f'{doc} ({heading}) differs from the spec table: python test/ros/test_params_kit.py')


if __name__ == '__main__':
    for doc, heading, kit in DOC_TABLES:
        path = ROOT / doc
        text = path.read_text()
        start, end = _table_span(text, heading)
        path.write_text(text[:start] + kit.describe() + text[end:])
    sys.exit(0)
