#!/usr/bin/env python3
"""Draws stereo_placement.svg: two eyes, a convex mirror (a circle in the
plane of the eyes), and for a target point behind the mirror the two eyes'
lines of sight, their reflections and where these meet. Left: a target
within the focal distance, whose reflected rays meet in front of the mirror
(the vertex is placed there). Right: a deeper target, whose reflected rays
diverge (no position serves both eyes). Exact reflection geometry in 2D;
distances in mm, the eyes' baseline exaggerated so the rays can be told apart."""
import math

R = 150.0            # mirror radius, mm (focal distance R/2)
EYE_Y = -450.0       # eyes in front of the mirror
IPD = 160.0          # exaggerated for the figure


def sub(a, b): return (a[0] - b[0], a[1] - b[1])
def add(a, b): return (a[0] + b[0], a[1] + b[1])
def mul(a, s): return (a[0] * s, a[1] * s)
def dot(a, b): return a[0] * b[0] + a[1] * b[1]
def unit(a):
    n = math.hypot(*a)
    return (a[0] / n, a[1] / n)


def first_hit(origin, d):
    """First intersection of origin + t d with the circle |x| = R."""
    b = dot(origin, d)
    c = dot(origin, origin) - R * R
    t = -b - math.sqrt(b * b - c)
    return add(origin, mul(d, t))


def reflect(d, n): return sub(d, mul(n, 2 * dot(d, n)))


def meet(p1, d1, p2, d2):
    """Closest approach of two lines: parameters along each."""
    w = sub(p1, p2)
    a, b, c, dd, e = dot(d1, d1), dot(d1, d2), dot(d2, d2), dot(d1, w), dot(d2, w)
    den = a * c - b * b
    return (b * e - c * dd) / den, (a * e - b * dd) / den


def panel(ox, target, title, note):
    eyes = [(-IPD / 2, EYE_Y), (IPD / 2, EYE_Y)]
    colours = ["#d62728", "#1f77b4"]
    out = []
    to_svg = lambda p: (ox + 260 + p[0] * 0.85, 100 + (p[1] - EYE_Y) * 0.85)
    def line(a, b, colour, dash="", width=1.6):
        (x1, y1), (x2, y2) = to_svg(a), to_svg(b)
        out.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" stroke="{colour}" '
                   f'stroke-width="{width}"{" stroke-dasharray=" + chr(34) + dash + chr(34) if dash else ""}/>')
    def dot_at(p, colour, r=4):
        x, y = to_svg(p)
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{r}" fill="{colour}"/>')
    def text(p, s, dx=8, dy=4, anchor="start"):
        x, y = to_svg(p)
        out.append(f'<text x="{x + dx:.1f}" y="{y + dy:.1f}" text-anchor="{anchor}">{s}</text>')
    cx, cy = to_svg((0, 0))
    out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="{R * 0.85:.1f}" fill="#dde6ee" stroke="#444" stroke-width="2"/>')
    out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="{R * 0.85 / 2:.1f}" fill="none" stroke="#888" stroke-dasharray="3 3"/>')
    rays = []
    for eye, colour in zip(eyes, colours):
        d = unit(sub(target, eye))
        s = first_hit(eye, d)
        r = reflect(d, unit(s))
        line(eye, s, colour)
        line(s, target, colour, "5 4", 1.2)  # what the eye perceives: straight on to the target
        rays.append((s, r, colour))
        dot_at(eye, colour)
    t1, t2 = meet(rays[0][0], rays[0][1], rays[1][0], rays[1][1])
    if t1 > 0 and t2 > 0:
        q = add(rays[0][0], mul(rays[0][1], t1))
        for s, r, colour in rays:
            line(s, q, colour)
        dot_at(q, "#2ca02c", 6)
        text(q, "q: the vertex is placed here", 10, 4)
    else:
        for s, r, colour in rays:
            line(s, add(s, mul(r, 260)), colour)
        text((40.0, -300.0), "the reflected rays diverge:", 0, 0)
        text((40.0, -300.0), "no position serves both eyes", 0, 18)
    dot_at(target, "#9467bd", 5)
    text(target, "p: target", 10, 5)
    text(eyes[0], "left eye", -10, 20, "end")
    text(eyes[1], "right eye", 10, 20)
    x, _ = to_svg((0, 0))
    out.append(f'<text x="{x:.1f}" y="30" text-anchor="middle" font-weight="bold">{title}</text>')
    out.append(f'<text x="{x:.1f}" y="50" text-anchor="middle">{note}</text>')
    return out


def main():
    body = []
    body += panel(0, (-45.0, -115.0), "target within the realisable volume",
                  "p just behind the surface, inside the focal distance (dotted)")
    body += panel(520, (-45.0, 0.0), "target too deep",
                  "p lies beyond the focal distance")
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="1040" height="700" viewBox="0 0 1040 700" '
           'font-family="sans-serif" font-size="13">',
           '<rect width="1040" height="700" fill="white"/>'] + body + [
           '<text x="20" y="665">solid: light from the sculpture to each eye; dashed: the line of sight as the eye '
           'perceives it, straight on to the target.</text>',
           '<text x="20" y="685">A convex mirror of radius 150 mm; the eyes 160 mm apart and 450 mm away here, '
           'to tell the rays apart.</text>',
           '</svg>']
    with open("stereo_placement.svg", "w") as f:
        f.write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
