"""viz_node's pure side (aerobee_sim.interface.description) and its shipped viewer configs: the URDF
against the vehicle file's numbers, the earth -> world transform against the WGS84 closed form,
event poses, and the RViz config / Foxglove layout against the topics the nodes publish."""
import json
import math
import xml.etree.ElementTree as ET

import pytest
import yaml

from aerobee_sim.config import load_scenario
from aerobee_sim.paths import config_dir
from aerobee_sim.interface import conversions, description, topics

ROOT = config_dir().parent
SCENARIO = config_dir() / 'scenarios' / 'aerobee150a_two_stage.yaml'


def _vehicle_raw():
    return yaml.safe_load((config_dir() / 'vehicle' / 'aerobee_150a_two_stage.yaml').read_text())


def _visual_extents(root):
    """(min x, max x, max radius of cylinders, max radial reach of boxes) over the visuals."""
    xs, radii, reach = [], [], []
    for visual in root.iter('visual'):
        x, y, z = (float(c) for c in visual.find('origin').get('xyz').split())
        geom = visual.find('geometry')
        cyl, box = geom.find('cylinder'), geom.find('box')
        if cyl is not None:
            half = 0.5 * float(cyl.get('length'))
            xs += [x - half, x + half]
            radii.append(float(cyl.get('radius')))
        else:
            chord, span, _ = (float(c) for c in box.get('size').split())
            reach.append(math.hypot(y, z) + 0.5 * span)
            xs += [x - 0.5 * chord, x + 0.5 * chord]
    return min(xs), max(xs), max(radii), max(reach)


@pytest.fixture
def view():
    return description.FlightView(load_scenario(SCENARIO).vehicle)


def test_urdf_links_joints_and_geometry_match_the_vehicle_file(view):
    raw = _vehicle_raw()
    sus, boo = raw['stages'][1]['geometry'], raw['stages'][0]['geometry']
    root = ET.fromstring(view.description())
    links = {link.get('name') for link in root.findall('link')}
    assert links == {'base_link', 'airframe', 'nose', 'sustainer_body', 'tail_fins',
                     'booster_body', 'booster_fins'}
    joints = {j.get('name'): (j.get('type'), j.find('parent').get('link'), j.find('child')
                              .get('link')) for j in root.findall('joint')}
    assert joints.pop(description.CG_JOINT) == ('prismatic', 'base_link', 'airframe')
    assert all(kind == 'fixed' and parent == 'airframe' for kind, parent, _ in joints.values())
    lo, hi, radius, reach = _visual_extents(root)
    sections = boo['body']['sections']
    # Overall length: the body's end, or a fin's trailing edge where it overhangs the base (the
    # booster fins do, beside the nozzle).
    fins = [sus['tail_fins'], boo['booster_fins']]
    length = max([sections[-1]['x_fore_m'] + sections[-1]['length_m']]
                 + [f['x_root_le_m'] + f['root_chord_m'] for f in fins]
                 + [f['x_tip_le_m'] + f['tip_chord_m'] for f in fins])
    assert (lo, hi) == pytest.approx((-length, 0.0), abs=1e-5)
    assert radius == pytest.approx(sus['body']['diameter_m'] / 2, rel=1e-5)
    assert reach == pytest.approx(sus['body']['diameter_m'] / 2 + sus['tail_fins']['span_m'],
                                  rel=1e-5)


def test_booster_separation_drops_its_links_and_leaves_a_body(view):
    assert not view.on_event({'event': 'liftoff', 't_s': 0.0})
    event = {'event': 'booster_separation', 't_s': 2.5, 'position_enu_m': [10.0, 20.0, 300.0],
             'euler_rad': [0.0, math.radians(80.0), 0.0]}
    assert view.on_event(event)
    links = {link.get('name') for link in ET.fromstring(view.description()).findall('link')}
    assert links == {'base_link', 'airframe', 'nose', 'sustainer_body', 'tail_fins'}
    body = view.bodies['booster']
    assert {p.name for p in body.parts} == {'booster_body', 'booster_fins'}
    assert body.position == (10.0, 20.0, 300.0)
    assert not view.on_event(event)               # a repeated event changes nothing
    # sim_node's booster/odom: a point mass, identity orientation; it moves the body, which
    # keeps the attitude it separated with
    q_separated = body.q_xyzw
    view.on_body_odom('booster', (12.0, 21.0, 250.0), (0.0, 0.0, 0.0, 1.0))
    assert body.position == (12.0, 21.0, 250.0) and body.q_xyzw == q_separated
    view.on_body_odom('booster', (12.0, 21.0, 240.0), (0.0, 0.0, 0.6, 0.8))
    assert body.q_xyzw == (0.0, 0.0, 0.6, 0.8)


def test_event_pose_points_the_nose_along_the_flight_direction():
    """Pitch 90 deg (core 3-2-1 from NED): the FLU x axis is ENU up."""
    _, q = description.pose_from_event({'position_enu_m': [0, 0, 0],
                                        'euler_rad': [0.0, math.pi / 2, 0.0]})
    axis = conversions.quat_rotate(conversions.xyzw_to_wxyz(q), (1.0, 0.0, 0.0))
    assert axis == pytest.approx((0.0, 0.0, 1.0), abs=1e-12)
    tip, _ = description.offset_pose((1.0, 2.0, 3.0), q, 5.0)
    assert tip == pytest.approx((1.0, 2.0, 8.0), abs=1e-12)


def test_earth_to_world_is_the_wgs84_launch_point_with_enu_axes():
    lat, lon, h = 32.4, -106.3, 1216.0
    (x, y, z), q = description.earth_to_world(lat, lon, h)
    a, f = 6378137.0, 1.0 / 298.257223563             # WGS84 (NIMA TR8350.2)
    e2 = f * (2.0 - f)
    p, l = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1.0 - e2 * math.sin(p) ** 2)
    assert (x, y, z) == pytest.approx(((n + h) * math.cos(p) * math.cos(l),
                                       (n + h) * math.cos(p) * math.sin(l),
                                       (n * (1.0 - e2) + h) * math.sin(p)), abs=1e-6)
    rot = conversions.xyzw_to_wxyz(q)
    east = conversions.quat_rotate(rot, (1.0, 0.0, 0.0))
    up = conversions.quat_rotate(rot, (0.0, 0.0, 1.0))
    assert east == pytest.approx((-math.sin(l), math.cos(l), 0.0), abs=1e-12)
    assert up == pytest.approx((math.cos(p) * math.cos(l), math.cos(p) * math.sin(l),
                                math.sin(p)), abs=1e-12)


def test_trajectory_is_decimated_bounded_and_restarts_on_a_reset():
    view = description.FlightView(load_scenario(SCENARIO).vehicle, trajectory_period_s=0.5,
                                  trajectory_max_poses=5)
    for k in range(101):                          # 1 s at 100 Hz
        view.on_odom(0.01 * k, (0.0, 0.0, float(k)), (0.0, 0.0, 0.0, 1.0))
    assert [round(t, 6) for t, _, _ in view.trajectory] == [0.0, 0.5, 1.0]
    for k in range(101, 1001):
        view.on_odom(0.01 * k, (0.0, 0.0, float(k)), (0.0, 0.0, 0.0, 1.0))
    assert len(view.trajectory) == 5 and view.trajectory[-1][0] == pytest.approx(10.0)
    assert view.on_odom(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    assert len(view.trajectory) == 1


# --- the shipped viewer configs --------------------------------------------------------------
def _published():
    """Topic (absolute) -> type of everything sim_node and viz_node publish."""
    from aerobee_sim.ros.viz_node import TOPICS
    out = {'/' + s.name.lstrip('/'): s.type_name for s in topics.PUBLISHED}
    out.update({'/' + name.lstrip('/'): kind for name, kind, _ in TOPICS})
    return out


RVIZ_TYPES = {'rviz_default_plugins/RobotModel': 'std_msgs/msg/String',
              'rviz_default_plugins/MarkerArray': 'visualization_msgs/msg/MarkerArray',
              'rviz_default_plugins/Path': 'nav_msgs/msg/Path',
              'rviz_default_plugins/Odometry': 'nav_msgs/msg/Odometry'}


def test_rviz_config_shows_what_the_nodes_publish():
    rviz = yaml.safe_load((ROOT / 'config' / 'rviz' / 'aerobee.rviz').read_text())
    manager = rviz['Visualization Manager']
    from aerobee_sim.interface.params import SPEC_BY_NAME
    assert manager['Global Options']['Fixed Frame'] == SPEC_BY_NAME['world_frame_id'].default
    published = _published()
    classes = set()
    for display in manager['Displays']:
        classes.add(display['Class'])
        if display['Class'] not in RVIZ_TYPES:
            continue
        topic = (display.get('Description Topic') or display['Topic'])
        assert published[topic['Value']] == RVIZ_TYPES[display['Class']], display['Name']
        if topic['Value'] == '/robot_description':   # latched: only a transient-local reader
            assert topic['Durability Policy'] == 'Transient Local'
        assert topic['Reliability Policy'] == 'Reliable'
    assert set(RVIZ_TYPES) | {'rviz_default_plugins/TF'} <= classes
    assert published['/tf'] == published['/tf_static'] == 'tf2_msgs/msg/TFMessage'


def test_foxglove_layout_shows_what_the_nodes_publish():
    layout = json.loads((ROOT / 'config' / 'foxglove' / 'aerobee_layout.json').read_text())
    published = _published()
    panels = layout['configById']
    three_d = panels['3D!aerobee']
    shown = set(three_d['topics']) | {three_d['layers']['urdf']['topic']}
    assert shown == {'/markers', '/trajectory', '/odom', '/robot_description'}
    assert shown <= set(published)
    plotted = set()
    for key, panel in panels.items():
        if not key.startswith('Plot!'):
            continue
        for path in panel['paths']:
            topic, _, fieldname = path['value'].partition('.')
            msg = topics.import_type(published[topic])
            assert fieldname in msg.get_fields_and_field_types(), path['value']
            plotted.add(topic)
    assert plotted == {'/navsat/fix', '/air/mach', '/air/dynamic_pressure'}
    # every panel of the layout tree is configured
    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node['first']) + leaves(node['second'])
    assert set(leaves(layout['layout'])) == set(panels)


def test_viz_node_parameters_are_checked_by_the_kit_naming_the_bad_one():
    from aerobee_sim.interface.params import ParameterError
    from aerobee_sim.ros.viz_node import VIZ
    assert VIZ.check({})['earth_frame_id'] == 'earth'
    for values, name in (({'marker_period_s': -1.0}, 'marker_period_s'),
                         ({'trajectory_max_poses': 1}, 'trajectory_max_poses'),
                         ({'earth_frame_id': 'odom'}, 'earth_frame_id'),
                         ({'frame_prefix': 'a b'}, 'frame_prefix'),
                         ({'height_m': float('inf')}, 'height_m'),
                         ({'marker_perod_s': 0.1}, 'marker_perod_s')):
        with pytest.raises(ParameterError) as err:
            VIZ.check(values)
        assert err.value.name == name
    assert 'did you mean marker_period_s' in str(err.value)
