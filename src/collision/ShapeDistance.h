/// @file ShapeDistance.h
/// @brief Certified answers to "is the ellipsoid body within a threshold of this convex shape?"
/// for boxes, balls, vertical cylinders and triangles, in closed form (internal header).
///
/// The test works on separating directions. For a unit direction u pointing from the shape S
/// towards the body E, the gap
///
///     gap(u) = min_{e in E} u.e - max_{x in S} u.x = u.p - w(u) - h_S(u),
///     w(u) = sqrt(u^T M u), M = R diag(r^2, r^2, h^2) R^T = r^2 I + (h^2 - r^2) z z^T,
///
/// is a lower bound on dist(E, S) (the planes u.x = max_S u.x and u.x = min_E u.x separate the
/// sets), and dist(E, S) is the largest gap over all u (the separating hyperplane theorem). The
/// point e(u) of E that reaches min_E u.e, p - M u / w(u), and the point of S nearest to it give
/// an upper bound |e(u) - proj_S(e(u))|. A direction settles the question when its gap exceeds the
/// threshold (plus a rounding allowance: the body is then free) or its pair lies within the
/// threshold (then it is near). The candidate directions are those of the shape's features: the
/// optimal direction lies in the normal cone of the feature that holds the nearest point of S, and
/// the candidate of each feature is that feature's optimum (a face's normal; for an edge the
/// direction between its line and E, from the distance between a point and the ellipse that E
/// projects to along the edge; for a vertex the direction between it and its nearest point of E).
/// So the candidates include the optimum, and only a distance within the rounding allowance of the
/// threshold, or an overlap no candidate pair witnesses, is left unsettled (ShapeVerdict::Unsure).
#pragma once

#include "flatlattice/collision/Body.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace flatlattice::detail
{
    /// Free: every point of the shape is farther than the threshold from the body (proven). Near:
    /// some point of the shape lies within the threshold of the body (proven; with threshold 0, the
    /// sets touch). Unsure: neither was proven; another test must decide.
    enum class ShapeVerdict
    {
        Free,
        Near,
        Unsure
    };

    /// Most steps of the ellipse root (EllipsoidBody::distance uses the same root): Newton's steps
    /// take 5-6 on average, from points on the surface to points 1e8 semi-axes away and for
    /// aspect ratios up to 1e8 (the bisection they replace took about 60); a step that would
    /// leave the bracket (rounding) halves it instead. A root still moving at the last step is
    /// within the bracket, and accurate in every case the tests draw.
    constexpr int kShapeRootSteps = 100;

    /// Root s of F(s) = (n0 / (s + r0))^2 + (z1 / (s + 1))^2 - 1 = 0, n0 = r0 z0, r0 >= 1, z0, z1 >
    /// 0 and g = z0^2 + z1^2 - 1 > 0 (Eberly, "Distance from a point to an ellipse, an ellipsoid,
    /// or a hyperellipsoid"): the root lies in [z1 - 1, |(n0, z1)| - 1], where F goes from >= 0 to
    /// <= 0, decreasing. Newton's method runs on H(s) = (F(s) + 1)^(-1/2) - 1, which rises through
    /// the same root and is nearly linear far from it (Newton on F itself crawls there, a factor
    /// 1.5 per step); the bracket keeps every step inside, and the root is found to within a few
    /// units in the last place, as the bisection's adjacent doubles.
    inline double shapeEllipseRoot(double r0, double z0, double z1, double g)
    {
        const double n0 = r0 * z0;
        double lo = z1 - 1.0;
        double hi = g < 0.0 ? 0.0 : std::sqrt(n0 * n0 + z1 * z1) - 1.0;
        double s = lo;
        for (int i = 0; i < kShapeRootSteps; ++i)
        {
            const double ip = 1.0 / (s + r0), iq = 1.0 / (s + 1.0);
            const double a = n0 * ip, b = z1 * iq;
            const double a2 = a * a, b2 = b * b;
            const double m = a2 + b2;  // F(s) + 1
            if (m > 1.0)
                lo = s;
            else if (m < 1.0)
                hi = s;
            else
                break;
            // s - H / H', with H' = -F' / (2 m^(3/2)) and -F' = 2 (a^2 ip + b^2 iq)
            double next = s + m * (std::sqrt(m) - 1.0) / (a2 * ip + b2 * iq);
            if (next == s)
                break;
            if (!(next > lo && next < hi))
            {
                next = 0.5 * (lo + hi);
                if (next == lo || next == hi)
                    break;  // the bracket holds two adjacent doubles
            }
            s = next;
        }
        return s;
    }

    /// The point (x0, x1) of the ellipse x^2/e0^2 + y^2/e1^2 = 1 (e0, e1 > 0, either larger)
    /// nearest to (y0, y1), y0, y1 >= 0. False when (y0, y1) lies in the closed ellipse.
    inline bool nearestOnEllipse(double e0, double e1, double y0, double y1, double &x0, double &x1)
    {
        const bool swapped = e0 < e1;
        if (swapped)
        {
            std::swap(e0, e1);
            std::swap(y0, y1);
        }
        const double z0 = y0 / e0, z1 = y1 / e1;
        const double g = z0 * z0 + z1 * z1 - 1.0;
        if (!(g > 0.0))
            return false;
        if (y1 > 0.0)
        {
            if (y0 > 0.0)
            {
                const double r0 = (e0 / e1) * (e0 / e1);
                const double s = shapeEllipseRoot(r0, z0, z1, g);
                x0 = r0 * y0 / (s + r0);
                x1 = y1 / (s + 1.0);
            }
            else
            {
                x0 = 0.0;
                x1 = e1;
            }
        }
        else
        {
            const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
            if (numer0 < denom0)
            {
                const double xde0 = numer0 / denom0;
                x0 = e0 * xde0;
                x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
            }
            else
            {
                x0 = e0;
                x1 = 0.0;
            }
        }
        if (swapped)
            std::swap(x0, x1);
        return true;
    }

    /// The body at a pose, with what the shape tests ask of it.
    class BodyAtPose
    {
    public:
        BodyAtPose(const EllipsoidBody &body, const BodyPose &pose)
          : p_(pose.position)
          , z_(pose.zAxis.normalized())
          , r_(body.radius())
          , h_(body.halfHeight())
          , r2_(r_ * r_)
          , k_(h_ * h_ - r_ * r_)
          , half_(body.halfExtents(z_))
          , reach_(body.reach())
        {
        }

        const Vec3 &centre() const { return p_; }
        /// Half extents of the body's axis-aligned bounding box.
        const Vec3 &halfExtents() const { return half_; }
        double reach() const { return reach_; }

        /// w(u) = max_{e in E} u.(e - p), u of any length.
        double width(const Vec3 &u) const
        {
            const double a = u.dot(z_);
            return std::sqrt(std::max(0.0, r2_ * u.squaredNorm() + k_ * a * a));
        }

        /// The point of E where u.e is least, u != 0.
        Vec3 lowest(const Vec3 &u) const
        {
            const Vec3 mu = r2_ * u + (k_ * u.dot(z_)) * z_;
            return p_ - mu / std::sqrt(std::max(0.0, mu.dot(u)));
        }

        /// The point e of E nearest to q; false when q lies in E. The body is a solid of revolution:
        /// the nearest point lies in the plane of the axis and q.
        bool nearest(const Vec3 &q, Vec3 &e) const
        {
            const Vec3 d = q - p_;
            const double axial = d.dot(z_);
            const Vec3 radialVector = d - axial * z_;
            const double radial = radialVector.norm();
            double x0 = 0.0, x1 = 0.0;
            if (!nearestOnEllipse(r_, h_, radial, std::abs(axial), x0, x1))
                return false;
            e = p_ + std::copysign(x1, axial) * z_;
            if (radial > 0.0)
                e += (x0 / radial) * radialVector;
            return true;
        }

        /// For the line a + t u (u unit): the direction n, perpendicular to u, from the line's point
        /// nearest to E to E's point nearest to the line (E projected along u is an ellipse in the
        /// plane normal to u; the line projects to a point). False when the line meets E.
        bool fromLine(const Vec3 &a, const Vec3 &u, Vec3 &n) const
        {
            const Vec3 helper = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
            const Vec3 b1 = u.cross(helper).normalized();
            const Vec3 b2 = u.cross(b1);
            const Vec3 q = p_ - a;
            const double c1 = b1.dot(q), c2 = b2.dot(q);  // the ellipse's centre, the line at 0
            const double z1 = b1.dot(z_), z2 = b2.dot(z_);
            const double m11 = r2_ + k_ * z1 * z1, m22 = r2_ + k_ * z2 * z2, m12 = k_ * z1 * z2;
            const double theta = 0.5 * std::atan2(2.0 * m12, m11 - m22);
            const double cs = std::cos(theta), sn = std::sin(theta);
            const double l1 = m11 * cs * cs + 2.0 * m12 * cs * sn + m22 * sn * sn;
            const double l2 = m11 * sn * sn - 2.0 * m12 * cs * sn + m22 * cs * cs;
            if (!(l1 > 0.0) || !(l2 > 0.0))
                return false;
            // the line's point relative to the ellipse's centre, in the ellipse's principal axes
            const double y1 = -c1 * cs - c2 * sn, y2 = c1 * sn - c2 * cs;
            double x1 = 0.0, x2 = 0.0;
            if (!nearestOnEllipse(std::sqrt(l1), std::sqrt(l2), std::abs(y1), std::abs(y2), x1, x2))
                return false;
            x1 = std::copysign(x1, y1);
            x2 = std::copysign(x2, y2);
            // nearest point of the ellipse, from the line's point: centre + x1 v1 + x2 v2
            const double n1 = c1 + x1 * cs - x2 * sn, n2 = c2 + x1 * sn + x2 * cs;
            n = n1 * b1 + n2 * b2;
            return true;
        }

        /// True when the segment a + t u, t in [t0, t1] (u unit), meets the closed body (a
        /// conservative answer: true within rounding of the body's surface).
        bool segmentMeets(const Vec3 &a, const Vec3 &u, double t0, double t1) const
        {
            // (x - p)^T M^{-1} (x - p) <= 1 with M^{-1} = I / r^2 + (1 / h^2 - 1 / r^2) z z^T
            const double k2 = 1.0 / (h_ * h_) - 1.0 / r2_;
            const Vec3 q = a - p_;
            const double uz = u.dot(z_), qz = q.dot(z_);
            const double A = u.squaredNorm() / r2_ + k2 * uz * uz;
            const double B = u.dot(q) / r2_ + k2 * uz * qz;
            const double C = q.squaredNorm() / r2_ + k2 * qz * qz - 1.0;
            const double disc = B * B - A * C;
            if (!(disc >= 0.0) || !(A > 0.0))
                return false;
            const double root = std::sqrt(disc);
            const double lo = (-B - root) / A, hi = (-B + root) / A;
            const double pad = 1e-12 * (1.0 + std::abs(t0) + std::abs(t1));
            return lo <= t1 + pad && hi >= t0 - pad;
        }

    private:
        Vec3 p_, z_;
        double r_, h_, r2_, k_;
        Vec3 half_;
        double reach_;
    };

    /// Runs candidate directions against one shape until one settles the question. Shape provides
    /// support(u) = max_{x in S} u.x, project(x) (the nearest point of S) and scale() (a bound on
    /// its coordinates' magnitude, for the rounding allowance).
    template <class Shape>
    class ShapeJudge
    {
    public:
        ShapeJudge(const BodyAtPose &body, const Shape &shape, double threshold)
          : body_(body), shape_(shape), threshold_(threshold)
        {
            // Every term of a gap is a few roundings of numbers no larger than this scale: the
            // allowance is many orders of magnitude above their error, and far below any margin.
            const double scale = std::max(body.centre().cwiseAbs().maxCoeff(), shape.scale()) + body.reach();
            allowance_ = 1e-9 * (1.0 + scale);
        }

        /// Tries direction n (from the shape towards the body, any length); true once settled.
        bool tryDirection(const Vec3 &n)
        {
            if (verdict_ != ShapeVerdict::Unsure)
                return true;
            const double length = n.norm();
            if (!(length > 0.0) || !std::isfinite(length))
                return false;
            const Vec3 u = n / length;
            const double gap = u.dot(body_.centre()) - body_.width(u) - shape_.support(u);
            if (gap > threshold_ + allowance_)
            {
                verdict_ = ShapeVerdict::Free;
                return true;
            }
            const Vec3 e = body_.lowest(u);
            if ((e - shape_.project(e)).norm() <= threshold_)
            {
                verdict_ = ShapeVerdict::Near;
                return true;
            }
            return false;
        }

        /// A point of the shape that lies in the body, or within the threshold of its centre: near.
        bool near()
        {
            verdict_ = ShapeVerdict::Near;
            return true;
        }

        /// Starts from the shape's point x0 nearest to the centre: near if the centre is within the
        /// threshold of it or it lies in the body; else tries the centre's direction and the
        /// direction between x0 and its nearest point of the body. True once settled.
        bool fromCentre()
        {
            const Vec3 &p = body_.centre();
            const Vec3 x0 = shape_.project(p);
            if ((p - x0).norm() <= threshold_)
                return near();
            if (tryDirection(p - x0))
                return true;
            Vec3 e;
            if (!body_.nearest(x0, e))
                return near();
            return tryDirection(e - x0);
        }

        /// A vertex v of the shape: near when it lies in the body, else its direction.
        bool vertex(const Vec3 &v)
        {
            Vec3 e;
            if (!body_.nearest(v, e))
                return near();
            return tryDirection(e - v);
        }

        /// The edge a + t u, t in [t0, t1] (u unit): near when it meets the body, else the direction
        /// of its line.
        bool edge(const Vec3 &a, const Vec3 &u, double t0, double t1)
        {
            Vec3 n;
            if (body_.fromLine(a, u, n))
                return tryDirection(n);
            if (body_.segmentMeets(a, u, t0, t1))
                return near();
            return false;
        }

        ShapeVerdict verdict() const { return verdict_; }

    private:
        const BodyAtPose &body_;
        const Shape &shape_;
        double threshold_, allowance_ = 0.0;
        ShapeVerdict verdict_ = ShapeVerdict::Unsure;
    };

    /// An axis-aligned box [lo, hi].
    struct BoxShape
    {
        Vec3 lo, hi;
        double support(const Vec3 &u) const
        {
            double s = 0.0;
            for (int i = 0; i < 3; ++i)
                s += u[i] * (u[i] > 0.0 ? hi[i] : lo[i]);
            return s;
        }
        Vec3 project(const Vec3 &x) const { return x.cwiseMax(lo).cwiseMin(hi); }
        double scale() const { return std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()); }
    };

    /// The ball of radius `radius` about `centre`.
    struct BallShape
    {
        Vec3 centre;
        double radius;
        double support(const Vec3 &u) const { return u.dot(centre) + radius * u.norm(); }
        Vec3 project(const Vec3 &x) const
        {
            const Vec3 d = x - centre;
            const double n = d.norm();
            return n <= radius ? x : Vec3(centre + (radius / n) * d);
        }
        double scale() const { return centre.cwiseAbs().maxCoeff() + radius; }
    };

    /// The cylinder of radius `radius` about the vertical axis through `centre`, |z - centre.z| <=
    /// halfHeight.
    struct CylinderShape
    {
        Vec3 centre;
        double radius, halfHeight;
        double support(const Vec3 &u) const
        {
            return u.dot(centre) + radius * std::hypot(u.x(), u.y()) + halfHeight * std::abs(u.z());
        }
        Vec3 project(const Vec3 &x) const
        {
            Vec3 d = x - centre;
            d.z() = std::clamp(d.z(), -halfHeight, halfHeight);
            const double radial = std::hypot(d.x(), d.y());
            if (radial > radius)
            {
                d.x() *= radius / radial;
                d.y() *= radius / radial;
            }
            return centre + d;
        }
        double scale() const { return centre.cwiseAbs().maxCoeff() + radius + halfHeight; }
        /// |x - project(x)| without project's hypot (sqrt of the sum of squares: both within an
        /// ulp or two of the truth, and coordinates stay far below where the squares overflow).
        double distance(const Vec3 &x) const
        {
            const double dx = x.x() - centre.x(), dy = x.y() - centre.y();
            const double radial = std::max(std::sqrt(dx * dx + dy * dy) - radius, 0.0);
            const double axial = std::max(std::abs(x.z() - centre.z()) - halfHeight, 0.0);
            return std::sqrt(radial * radial + axial * axial);
        }
    };

    /// The closed triangle abc, with its unit normal.
    struct TriangleShape
    {
        Vec3 a, b, c, normal;
        double support(const Vec3 &u) const { return std::max({u.dot(a), u.dot(b), u.dot(c)}); }
        /// The nearest point of the triangle (Ericson, Real-Time Collision Detection, 5.1.5).
        Vec3 project(const Vec3 &p) const
        {
            const Vec3 ab = b - a, ac = c - a, ap = p - a;
            const double d1 = ab.dot(ap), d2 = ac.dot(ap);
            if (d1 <= 0.0 && d2 <= 0.0)
                return a;
            const Vec3 bp = p - b;
            const double d3 = ab.dot(bp), d4 = ac.dot(bp);
            if (d3 >= 0.0 && d4 <= d3)
                return b;
            const double vc = d1 * d4 - d3 * d2;
            if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
                return a + (d1 / (d1 - d3)) * ab;
            const Vec3 cp = p - c;
            const double d5 = ab.dot(cp), d6 = ac.dot(cp);
            if (d6 >= 0.0 && d5 <= d6)
                return c;
            const double vb = d5 * d2 - d1 * d6;
            if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
                return a + (d2 / (d2 - d6)) * ac;
            const double va = d3 * d6 - d5 * d4;
            if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
                return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
            const double denom = 1.0 / (va + vb + vc);
            return a + ab * (vb * denom) + ac * (vc * denom);
        }
        double scale() const
        {
            return std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()});
        }
    };

    /// Is dist(body, box) <= threshold? Features are enumerated by the side of the box each axis of
    /// the body's bounding box reaches (below, across, above): the nearest point of the body lies
    /// in that box, so its feature is among them.
    inline ShapeVerdict judgeBox(const BodyAtPose &body, const BoxShape &box, double threshold)
    {
        ShapeJudge<BoxShape> judge(body, box, threshold);
        if (judge.fromCentre())
            return judge.verdict();
        const Vec3 &p = body.centre();
        const Vec3 &half = body.halfExtents();
        bool side[3][3];  // side[i][s + 1]: the body reaches side s (-1 below, 0 across, 1 above) of axis i
        for (int i = 0; i < 3; ++i)
        {
            side[i][0] = p[i] - half[i] < box.lo[i];
            side[i][1] = p[i] - half[i] <= box.hi[i] && p[i] + half[i] >= box.lo[i];
            side[i][2] = p[i] + half[i] > box.hi[i];
        }
        for (int i = 0; i < 3; ++i)  // faces
            for (int s = -1; s <= 1; s += 2)
                if (side[i][s + 1] && judge.tryDirection(static_cast<double>(s) * Vec3::Unit(i)))
                    return judge.verdict();
        for (int sx = -1; sx <= 1; sx += 2)  // vertices
            for (int sy = -1; sy <= 1; sy += 2)
                for (int sz = -1; sz <= 1; sz += 2)
                    if (side[0][sx + 1] && side[1][sy + 1] && side[2][sz + 1] &&
                        judge.vertex(Vec3(sx > 0 ? box.hi.x() : box.lo.x(), sy > 0 ? box.hi.y() : box.lo.y(),
                                          sz > 0 ? box.hi.z() : box.lo.z())))
                        return judge.verdict();
        for (int k = 0; k < 3; ++k)  // edges along axis k
        {
            const int i = (k + 1) % 3, j = (k + 2) % 3;
            for (int si = -1; si <= 1; si += 2)
                for (int sj = -1; sj <= 1; sj += 2)
                {
                    if (!side[i][si + 1] || !side[j][sj + 1] || !side[k][1])
                        continue;
                    Vec3 a;
                    a[i] = si > 0 ? box.hi[i] : box.lo[i];
                    a[j] = sj > 0 ? box.hi[j] : box.lo[j];
                    a[k] = box.lo[k];
                    if (judge.edge(a, Vec3::Unit(k), 0.0, box.hi[k] - box.lo[k]))
                        return judge.verdict();
                }
        }
        return judge.verdict();
    }

    /// Is dist(body, ball) <= threshold? Exact: the ball's centre's nearest point of the body.
    inline ShapeVerdict judgeBall(const BodyAtPose &body, const BallShape &ball, double threshold)
    {
        ShapeJudge<BallShape> judge(body, ball, threshold);
        if (!judge.vertex(ball.centre))
            (void)judge.fromCentre();
        return judge.verdict();
    }

    /// Is dist(body, cylinder) <= threshold? Exact for the lateral surface and the end discs; near
    /// a rim the directions of a few alternating projections are tried, and what they leave is
    /// Unsure.
    inline ShapeVerdict judgeCylinder(const BodyAtPose &body, const CylinderShape &cylinder, double threshold)
    {
        ShapeJudge<CylinderShape> judge(body, cylinder, threshold);
        if (judge.fromCentre())
            return judge.verdict();
        const Vec3 &p = body.centre();
        const double hz = body.halfExtents().z();
        if (p.z() + hz > cylinder.centre.z() + cylinder.halfHeight && judge.tryDirection(Vec3::UnitZ()))
            return judge.verdict();
        if (p.z() - hz < cylinder.centre.z() - cylinder.halfHeight && judge.tryDirection(-Vec3::UnitZ()))
            return judge.verdict();
        // the lateral surface: the body against the axis, less the radius
        {
            Vec3 n;
            if (body.fromLine(cylinder.centre, Vec3::UnitZ(), n) && judge.tryDirection(n))
                return judge.verdict();
        }
        Vec3 x = cylinder.project(p);
        for (int i = 0; i < 6; ++i)
        {
            Vec3 e;
            if (!body.nearest(x, e))
                return ShapeVerdict::Near;
            if (judge.tryDirection(e - x))
                return judge.verdict();
            x = cylinder.project(e);
        }
        return judge.verdict();
    }

    /// Is dist(body, triangle) <= threshold? Its seven features: the face, three vertices, three
    /// edges.
    inline ShapeVerdict judgeTriangle(const BodyAtPose &body, const TriangleShape &t, double threshold)
    {
        ShapeJudge<TriangleShape> judge(body, t, threshold);
        if (judge.fromCentre())
            return judge.verdict();
        const double side = t.normal.dot(body.centre() - t.a);
        if (judge.tryDirection(side >= 0.0 ? t.normal : Vec3(-t.normal)))
            return judge.verdict();
        if (judge.vertex(t.a) || judge.vertex(t.b) || judge.vertex(t.c))
            return judge.verdict();
        const Vec3 *corners[3] = {&t.a, &t.b, &t.c};
        for (int i = 0; i < 3; ++i)
        {
            const Vec3 &from = *corners[i], &to = *corners[(i + 1) % 3];
            const Vec3 d = to - from;
            const double length = d.norm();
            if (judge.edge(from, d / length, 0.0, length))
                return judge.verdict();
        }
        return judge.verdict();
    }
}  // namespace flatlattice::detail
