"""Write the URDF of a planar serial chain of uniform bars (for the inertia and URDF tests)."""

from __future__ import annotations


def planar_chain_urdf(
    lengths, masses, widths, thickness, lower, upper, velocity, name="planar_chain"
) -> str:
    """URDF text: revolute joints about z, link i a box l_i × w_i × t with its centre at l_i / 2.

    Box inertias about the centre: I_xx = m (w² + t²) / 12, I_yy = m (l² + t²) / 12,
    I_zz = m (l² + w²) / 12 (the last is the planar I_i of statadj.model.inertia).
    """
    lengths, masses, widths, lower, upper, velocity = (
        [float(v) for v in a] for a in (lengths, masses, widths, lower, upper, velocity)
    )
    thickness = float(thickness)
    parts = [f'<robot name="{name}">', '  <link name="base"/>']
    parent, offset = "base", 0.0
    for i, (ell, m, w) in enumerate(zip(lengths, masses, widths, strict=True), start=1):
        ixx = m * (w**2 + thickness**2) / 12
        iyy = m * (ell**2 + thickness**2) / 12
        izz = m * (ell**2 + w**2) / 12
        parts += [
            f'  <joint name="joint{i}" type="revolute">',
            f'    <parent link="{parent}"/><child link="link{i}"/>',
            f'    <origin xyz="{offset!r} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>',
            f'    <limit lower="{lower[i - 1]!r}" upper="{upper[i - 1]!r}" '
            f'velocity="{velocity[i - 1]!r}" effort="10"/>',
            "  </joint>",
            f'  <link name="link{i}">',
            f'    <inertial><origin xyz="{ell / 2!r} 0 0" rpy="0 0 0"/><mass value="{m!r}"/>',
            f'      <inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/>',
            "    </inertial>",
            "  </link>",
        ]
        parent, offset = f"link{i}", float(ell)
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


#: The shipped tests/data/three_link.urdf: links, masses (kg), widths and thickness (m), limits.
THREE_LINK = {
    "lengths": [0.5, 0.4, 0.3],
    "masses": [2.0, 1.5, 1.0],
    "widths": [0.05, 0.04, 0.03],
    "thickness": 0.02,
    "lower": [-1.2345, -0.5, 0.125],
    "upper": [2.5, 1.75, 2.0625],
    "velocity": [1.5, 2.25, 3.125],
}

if __name__ == "__main__":  # regenerate the shipped file: python -m tests.planar_urdf
    print(planar_chain_urdf(name="three_link", **THREE_LINK), end="")
