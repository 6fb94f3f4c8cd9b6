//! The URDF catalogue of bad input: each case the bundled planar arm's URDF with one thing
//! wrong, with the error expected — message fragment, and the line and column for malformed
//! XML. None panics; every message names what was expected.

use myoinverse::skeleton::KinematicTree;

const URDF: &str = include_str!("../models/planar_arm/planar_arm.urdf");

fn error_of(text: &str) -> String {
    match KinematicTree::from_urdf_str(text, "arm.urdf") {
        Ok(_) => panic!("the URDF loaded: expected an error"),
        Err(e) => e.to_string(),
    }
}

fn with(from: &str, to: &str) -> String {
    assert!(URDF.contains(from), "`{from}` is not in the URDF");
    URDF.replacen(from, to, 1)
}

fn expect(text: &str, start: &str, fragments: &[&str]) {
    let e = error_of(text);
    assert!(e.starts_with(start), "expected `{start}...`: {e}");
    for f in fragments {
        assert!(e.contains(f), "expected `{f}` in: {e}");
    }
}

#[test]
fn the_base_loads() {
    KinematicTree::from_urdf_str(URDF, "arm.urdf").unwrap();
}

#[test]
fn malformed_xml_is_reported_at_its_line_and_column() {
    let lines = URDF.trim_end().lines().count();
    let text = URDF.trim_end().trim_end_matches("</robot>");
    expect(
        text,
        &format!("arm.urdf:{}:", lines),
        &["malformed XML", "<robot> is not closed", "expected </robot>"],
    );
    // an element left open holds the next ones: the end tag that does not match is reported
    let text = with("<link name=\"thorax\"/>", "<link name=\"thorax\">");
    let line = text[..text.find("</robot>").unwrap()].matches('\n').count() + 1;
    expect(
        &text,
        &format!("arm.urdf:{line}:1:"),
        &["malformed XML", "expected `</link>`, but `</robot>` was found"],
    );
    expect("hello", "arm.urdf:", &["malformed XML", "expected one root element"]);
    expect("", "arm.urdf:1:1:", &["expected one root element (<robot>), found 0"]);
    let text = with("<mass value=\"2.0\"/>", "<mass value=\"2.0\"/ >");
    expect(&text, "arm.urdf:", &["malformed XML"]);
}

#[test]
fn unknown_and_unsupported_joint_types_list_the_supported_ones() {
    expect(
        &with("type=\"revolute\"", "type=\"hinge\""),
        "arm.urdf",
        &["unknown variant `hinge`", "expected one of `revolute`"],
    );
    for kind in ["floating", "planar"] {
        let e = error_of(&with("type=\"revolute\"", &format!("type=\"{kind}\"")));
        assert!(
            e.contains("is not supported (revolute, continuous, prismatic and fixed are)"),
            "{e}"
        );
        assert!(e.contains("joint 'shoulder_flexion'"), "{e}");
    }
}

#[test]
fn missing_or_impossible_inertia_and_mass_name_the_link_or_field() {
    let inertia = "      <inertia ixx=\"0.018662\" ixy=\"0\" ixz=\"0\" iyy=\"0.018662\" iyz=\"0\" izz=\"0.002333\"/>\n";
    expect(&with(inertia, ""), "arm.urdf", &["missing field `inertia`"]);
    expect(
        &with("      <mass value=\"2.0\"/>\n", ""),
        "arm.urdf",
        &["missing field `mass`"],
    );
    expect(
        &with("<mass value=\"2.0\"/>", "<mass value=\"-2.0\"/>"),
        "arm.urdf",
        &["link 'humerus'", "mass -2 kg must be finite and >= 0"],
    );
    expect(
        &with("<mass value=\"2.0\"/>", "<mass value=\"NaN\"/>"),
        "arm.urdf",
        &["mass NaN kg"],
    );
    expect(
        &with("<mass value=\"2.0\"/>", "<mass value=\"two\"/>"),
        "arm.urdf",
        &["invalid float literal"],
    );
    expect(
        &with("ixx=\"0.018662\"", "ixx=\"-0.018662\""),
        "arm.urdf",
        &["link 'humerus'", "not physical"],
    );
}

#[test]
fn bad_axes_links_and_trees_name_the_joint_or_link() {
    expect(
        &with("<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 -1\"/>"),
        "arm.urdf",
        &["expected 3 found 2"],
    );
    expect(
        &with("<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 0 0\"/>"),
        "arm.urdf",
        &["joint 'shoulder_flexion'", "zero vector"],
    );
    expect(
        &with("<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 NaN 0\"/>"),
        "arm.urdf",
        &["must be three finite numbers"],
    );
    expect(
        &with("<parent link=\"thorax\"/>", "<parent link=\"chest\"/>"),
        "arm.urdf",
        &["parent link 'chest' is not defined"],
    );
    expect(
        &with("<link name=\"forearm\">", "<link name=\"humerus\">"),
        "arm.urdf",
        &["body 'humerus' is defined twice"],
    );
    expect("<robot name=\"r\"></robot>", "arm.urdf", &["needs at least one body"]);
}
