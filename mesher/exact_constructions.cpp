// The mesher's hot exact constructions as single lazy nodes evaluated in integers: chart lines
// (lineThrough, planeLine), their meeting points (meet) and the lift of chart points to their
// plane (PlaneProjection::lift).
//
// Built from Epeck's number type, a meet() was a DAG of about ten lazy numbers (three products
// and differences per line coefficient, Cramer's rule over them), and a lift another six, each
// of which, evaluated exactly, is one rational operation that normalises its result with gcds.
// Here a line keeps the intervals of its coefficients and, computed once on first exact use,
// integer coefficients: a positive multiple of the rational ones, with one common denominator
// dropped (Cramer's rule does not see the scale of a line). A meeting point is then one node
// whose interval is Cramer's rule on the coefficient intervals (the same interval operations,
// in the same order, as the DAG it replaces) and whose exact value is six integer products,
// three differences and one normalisation per coordinate. Equal rationals are equal canonical
// fractions, so the exact values are those of the old constructions, bit for bit.
#include <gmpxx.h>

#include <mutex>
#include <typeinfo>
#include <utility>

#include "kernel.h"

namespace dmesh::exact {

namespace {

using I = CGAL::Interval_nt<false>;
using ET = FT::ET;  // mpq_class
using AK = K::Approximate_kernel;
using EK = K::Exact_kernel;
using E2A = K::E2A;
using Protect = CGAL::Protect_FPU_rounding<true>;

static_assert(std::is_same_v<ET, mpq_class>, "the integer evaluation assumes GMP rationals");

/// num / den as a canonical rational (den != 0); consumes both.
mpq_class ratio(mpz_class& num, mpz_class& den) {
    mpq_class q;
    mpz_swap(mpq_numref(q.get_mpq_t()), num.get_mpz_t());
    mpz_swap(mpq_denref(q.get_mpq_t()), den.get_mpz_t());
    mpq_canonicalize(q.get_mpq_t());
    return q;
}

/// out[i] = v[i] * L, L the least common multiple of the denominators (positive; given in
/// `lcm` when asked for).
template <size_t N>
void integerize(const std::array<const mpq_class*, N>& v, std::array<mpz_class, N>& out,
                mpz_class* lcm = nullptr) {
    bool same = true;
    for (size_t i = 1; i < N; ++i) same = same && v[i]->get_den() == v[0]->get_den();
    if (same) {
        for (size_t i = 0; i < N; ++i) out[i] = v[i]->get_num();
        if (lcm) *lcm = v[0]->get_den();
        return;
    }
    mpz_class L = v[0]->get_den();
    for (size_t i = 1; i < N; ++i) mpz_lcm(L.get_mpz_t(), L.get_mpz_t(), v[i]->get_den_mpz_t());
    mpz_class f;
    for (size_t i = 0; i < N; ++i) {
        mpz_divexact(f.get_mpz_t(), L.get_mpz_t(), v[i]->get_den_mpz_t());
        out[i] = v[i]->get_num() * f;
    }
    if (lcm) *lcm = std::move(L);
}

/// The homogeneous integer coordinates (X, Y, W), W > 0, of a chart point's exact value.
void homogeneous(const EK::Point_2& p, mpz_class& X, mpz_class& Y, mpz_class& W) {
    const mpq_class& x = p.x();
    const mpq_class& y = p.y();
    if (x.get_den() == y.get_den()) {
        X = x.get_num();
        Y = y.get_num();
        W = x.get_den();
    } else {
        X = x.get_num() * y.get_den();
        Y = y.get_num() * x.get_den();
        W = x.get_den() * y.get_den();
    }
}

}  // namespace

/// A plane's integer coefficients (a positive multiple of the rational ones), on first use.
struct PlaneIntegers {
    Plane3 plane;
    mutable std::once_flag once;
    mutable std::array<mpz_class, 4> c;

    explicit PlaneIntegers(const Plane3& pl) : plane(pl) {}
    const std::array<mpz_class, 4>& exact() const {
        std::call_once(once, [this] {
            const auto& e = CGAL::exact(plane);
            const std::array<mpq_class, 4> q{e.a(), e.b(), e.c(), e.d()};
            integerize<4>({&q[0], &q[1], &q[2], &q[3]}, c);
        });
        return c;
    }
};

std::shared_ptr<const PlaneIntegers> planeIntegers(const Plane3& pl) {
    return std::make_shared<const PlaneIntegers>(pl);
}

/// A chart line: its coefficients' intervals, and integer coefficients on first exact use
/// (evaluate(), which then lets go of what it was made from).
struct ChartLineRep {
    std::array<I, 3> approx;
    mutable std::once_flag once;
    mutable std::array<mpz_class, 3> c;

    explicit ChartLineRep(const std::array<I, 3>& a) : approx(a) {}
    virtual ~ChartLineRep() = default;
    ChartLineRep(const ChartLineRep&) = delete;
    ChartLineRep& operator=(const ChartLineRep&) = delete;

    virtual void evaluate() const = 0;
    const std::array<mpz_class, 3>& exact() const {
        std::call_once(once, [this] { evaluate(); });
        return c;
    }
};

namespace {

/// The line through two chart points: the cross product of their homogeneous coordinates.
struct ThroughLine final : ChartLineRep {
    mutable Point2 p, q;
    ThroughLine(const std::array<I, 3>& a, const Point2& p_, const Point2& q_)
        : ChartLineRep(a), p(p_), q(q_) {}
    void evaluate() const override {
        mpz_class Xp, Yp, Wp, Xq, Yq, Wq;
        homogeneous(CGAL::exact(p), Xp, Yp, Wp);
        homogeneous(CGAL::exact(q), Xq, Yq, Wq);
        c[0] = Yp * Wq - Yq * Wp;
        c[1] = Xq * Wp - Xp * Wq;
        c[2] = Xp * Yq - Xq * Yp;
        p = Point2();
        q = Point2();
    }
};

using VectorRep3 = CGAL::Lazy_rep<AK::Vector_3, EK::Vector_3, E2A>;

/// The rep of a lazy object (CGAL keeps the pointer protected; a member pointer formed in a
/// derived class reads it from any handle).
struct HandleRep : CGAL::Handle {
    static const CGAL::Rep* of(const CGAL::Handle& h) { return h.*(&HandleRep::PTR); }
};

/// The cross product u x v of two vectors: integer coordinates C over a positive denominator D
/// (u = U / L_u, v = V / L_v, C = U x V, D = L_u L_v), computed once; the exact value is C / D.
/// A plane line given this vector as its normal takes C itself (its scale does not matter).
class CrossRep final : public VectorRep3 {
    mutable Vector3 u_, v_;
    mutable std::once_flag once_;
    mutable std::array<mpz_class, 3> C_;
    mutable mpz_class D_;

public:
    CrossRep(const AK::Vector_3& a, const Vector3& u, const Vector3& v)
        : VectorRep3(a), u_(u), v_(v) {}
    /// C, and D when asked for.
    const std::array<mpz_class, 3>& integers(const mpz_class** D = nullptr) const {
        std::call_once(once_, [this] {
            const EK::Vector_3& eu = CGAL::exact(u_);
            const EK::Vector_3& ev = CGAL::exact(v_);
            std::array<mpz_class, 3> U, V;
            mpz_class Lu, Lv;
            integerize<3>({&eu.x(), &eu.y(), &eu.z()}, U, &Lu);
            integerize<3>({&ev.x(), &ev.y(), &ev.z()}, V, &Lv);
            C_[0] = U[1] * V[2] - U[2] * V[1];
            C_[1] = U[2] * V[0] - U[0] * V[2];
            C_[2] = U[0] * V[1] - U[1] * V[0];
            D_ = Lu * Lv;
            u_ = Vector3();
            v_ = Vector3();
        });
        if (D) *D = &D_;
        return C_;
    }
    void update_exact() const override {
        const mpz_class* D;
        const std::array<mpz_class, 3>& C = integers(&D);
        mpz_class x = C[0], y = C[1], z = C[2], dx = *D, dy = *D, dz = *D;
        auto* pet = new
            typename VectorRep3::Indirect(EK::Vector_3(ratio(x, dx), ratio(y, dy), ratio(z, dz)));
        this->set_at(pet);
        this->set_ptr(pet);
    }
};

/// The trace of a plane P on the chart's plane R: (R_k P_u - P_k R_u, R_k P_v - P_k R_v,
/// R_k P_3 - P_k R_3) over the integer coefficients of both planes. `Source` gives P's integer
/// coefficients (a positive multiple of the rational ones) and lets go of what it holds.
template <class Source>
struct PlaneLine final : ChartLineRep {
    mutable std::shared_ptr<const PlaneIntegers> R;
    mutable Source P;
    int k;  ///< the chart's dropped axis
    PlaneLine(const std::array<I, 3>& a, std::shared_ptr<const PlaneIntegers> r, Source p, int k_)
        : ChartLineRep(a), R(std::move(r)), P(std::move(p)), k(k_) {}
    void evaluate() const override {
        const std::array<mpz_class, 4>& r = R->exact();
        std::array<mpz_class, 4> q;
        P.integers(q);
        const auto K_ = size_t(k);
        const auto [U, V] = chartAxes(k);
        c[0] = r[K_] * q[U] - q[K_] * r[U];
        c[1] = r[K_] * q[V] - q[K_] * r[V];
        c[2] = r[K_] * q[3] - q[K_] * r[3];
        R.reset();
        P = Source();
    }
};

/// P as four lazy numbers.
struct FromNumbers {
    std::array<FT, 4> P;
    void integers(std::array<mpz_class, 4>& q) const {
        integerize<4>({&P[0].exact(), &P[1].exact(), &P[2].exact(), &P[3].exact()}, q);
    }
};

/// P as the plane through o with normal n: (N d_o, -(N . O)) with n = N / d_n, o = O / d_o.
struct FromNormal {
    Vector3 n;
    Point3 o;
    void integers(std::array<mpz_class, 4>& q) const {
        std::array<mpz_class, 3> N, O;
        if (const auto* cross = dynamic_cast<const CrossRep*>(HandleRep::of(n))) {
            N = cross->integers();
        } else {
            const EK::Vector_3& en = CGAL::exact(n);
            integerize<3>({&en.x(), &en.y(), &en.z()}, N);
        }
        const EK::Point_3& eo = CGAL::exact(o);
        mpz_class L;
        integerize<3>({&eo.x(), &eo.y(), &eo.z()}, O, &L);
        q[0] = N[0] * L;
        q[1] = N[1] * L;
        q[2] = N[2] * L;
        q[3] = -(N[0] * O[0] + N[1] * O[1] + N[2] * O[2]);
    }
};

/// P as another polygon's plane, with its cached integers.
struct FromPlane {
    std::shared_ptr<const PlaneIntegers> P;
    void integers(std::array<mpz_class, 4>& q) const { q = P->exact(); }
};

using PointRep2 = CGAL::Lazy_rep<AK::Point_2, EK::Point_2, E2A>;
using PointRep3 = CGAL::Lazy_rep<AK::Point_3, EK::Point_3, E2A>;

/// The meeting point of two chart lines. It keeps its lines (onLine, sameMeet).
class MeetRep final : public PointRep2 {
    const std::shared_ptr<const ChartLineRep> l_, m_;

public:
    MeetRep(const AK::Point_2& a, std::shared_ptr<const ChartLineRep> l,
            std::shared_ptr<const ChartLineRep> m)
        : PointRep2(a), l_(std::move(l)), m_(std::move(m)) {}
    const ChartLineRep& l() const { return *l_; }
    const ChartLineRep& m() const { return *m_; }
    void update_exact() const override {
        const std::array<mpz_class, 3>& L = l_->exact();
        const std::array<mpz_class, 3>& M = m_->exact();
        mpz_class den = L[0] * M[1] - M[0] * L[1];
        mpz_class xn = L[1] * M[2] - M[1] * L[2];
        mpz_class yn = L[2] * M[0] - M[2] * L[0];
        mpz_class den2 = den;
        auto* pet = new typename PointRep2::Indirect(EK::Point_2(ratio(xn, den), ratio(yn, den2)));
        this->set_at(pet);
        this->set_ptr(pet);
    }
};

/// A chart point lifted to its plane: the dropped coordinate from the plane equation.
class LiftRep final : public PointRep3 {
    mutable Point2 q_;
    mutable std::shared_ptr<const PlaneIntegers> plane_;
    int axis_;

public:
    LiftRep(const AK::Point_3& a, const Point2& q, std::shared_ptr<const PlaneIntegers> plane,
            int axis)
        : PointRep3(a), q_(q), plane_(std::move(plane)), axis_(axis) {}
    void update_exact() const override {
        const std::array<mpz_class, 4>& P = plane_->exact();
        const EK::Point_2& e = CGAL::exact(q_);
        const mpq_class& u = e.x();
        const mpq_class& v = e.y();
        const int k = axis_;
        const size_t K_ = size_t(k);
        const auto [U, V] = chartAxes(k);
        // -(P_u u + P_v v + P_3) / P_k with u = un / ud, v = vn / vd.
        mpz_class num, den;
        if (u.get_den() == v.get_den()) {
            num = P[U] * u.get_num() + P[V] * v.get_num() + P[3] * u.get_den();
            den = P[K_] * u.get_den();
        } else {
            const mpz_class w = u.get_den() * v.get_den();
            num = P[U] * u.get_num() * v.get_den() + P[V] * v.get_num() * u.get_den() + P[3] * w;
            den = P[K_] * w;
        }
        mpz_neg(num.get_mpz_t(), num.get_mpz_t());
        mpq_class d = ratio(num, den);
        auto point = [&]() -> EK::Point_3 {
            switch (k) {
                case 0:
                    return EK::Point_3(std::move(d), u, v);
                case 1:
                    return EK::Point_3(v, std::move(d), u);
                default:
                    return EK::Point_3(u, v, std::move(d));
            }
        };
        auto* pet = new typename PointRep3::Indirect(point());
        this->set_at(pet);
        this->set_ptr(pet);
        q_ = Point2();
        plane_.reset();
    }
};

}  // namespace

ChartLine lineThrough(const Point2& p, const Point2& q) {
    const auto& a = p.approx();
    const auto& b = q.approx();
    std::array<I, 3> iv;
    {
        Protect guard;
        iv = {a.y() - b.y(), b.x() - a.x(), a.x() * b.y() - b.x() * a.y()};
    }
    return {std::make_shared<const ThroughLine>(iv, p, q)};
}

namespace {

/// The chart line of the plane whose coefficient intervals are p, exact from `source`.
template <class Source>
ChartLine planeLineOf(const PlaneProjection& proj, const std::array<I, 4>& p, Source source) {
    const auto& R = proj.plane.approx();
    const std::array<I, 4> r{R.a(), R.b(), R.c(), R.d()};
    const int k = proj.dropAxis;
    const auto K_ = size_t(k);
    const auto [U, V] = chartAxes(k);
    std::array<I, 3> a;
    {
        Protect guard;
        a = {r[K_] * p[U] - p[K_] * r[U], r[K_] * p[V] - p[K_] * r[V], r[K_] * p[3] - p[K_] * r[3]};
    }
    return {std::make_shared<const PlaneLine<Source>>(
        a, proj.integers ? proj.integers : planeIntegers(proj.plane), std::move(source), k)};
}

}  // namespace

ChartLine planeLine(const PlaneProjection& proj, const std::array<FT, 4>& P) {
    return planeLineOf(proj, {P[0].approx(), P[1].approx(), P[2].approx(), P[3].approx()},
                       FromNumbers{P});
}

ChartLine planeLine(const PlaneProjection& proj, const Vector3& n, const Point3& o) {
    const auto& na = n.approx();
    const auto& oa = o.approx();
    I d;
    {
        // The interval operations of planeCoefficients(n, o), in its order.
        Protect guard;
        d = -(na.x() * oa.x() + na.y() * oa.y() + na.z() * oa.z());
    }
    return planeLineOf(proj, {na.x(), na.y(), na.z(), d}, FromNormal{n, o});
}

ChartLine planeLine(const PlaneProjection& proj, const PlaneProjection& other) {
    const auto& pa = other.plane.approx();
    return planeLineOf(proj, {pa.a(), pa.b(), pa.c(), pa.d()},
                       FromPlane{other.integers ? other.integers : planeIntegers(other.plane)});
}

namespace {

/// Whether integer line coefficients (a, b, c) are no line (a = b = 0: through two equal
/// points).
bool degenerate(const std::array<mpz_class, 3>& c) { return sgn(c[0]) == 0 && sgn(c[1]) == 0; }

}  // namespace

bool sameLine(const ChartLine& l, const ChartLine& m) {
    if (l.rep == m.rep) return true;
    const std::array<I, 3>& a = l.rep->approx;
    const std::array<I, 3>& b = m.rep->approx;
    constexpr std::array<std::pair<size_t, size_t>, 3> minors{{{0, 1}, {0, 2}, {1, 2}}};
    {
        Protect guard;
        for (const auto& [i, j] : minors)
            if (!CGAL::possibly(a[i] * b[j] - a[j] * b[i] == 0)) return false;
    }
    const std::array<mpz_class, 3>& A = l.rep->exact();
    const std::array<mpz_class, 3>& B = m.rep->exact();
    if (degenerate(A) || degenerate(B)) return false;  // through two equal points: no line
    for (const auto& [i, j] : minors)
        if (A[i] * B[j] != A[j] * B[i]) return false;
    return true;
}

Point2 meet(const ChartLine& l, const ChartLine& m) {
    const std::array<I, 3>& a = l.rep->approx;
    const std::array<I, 3>& b = m.rep->approx;
    AK::Point_2 approx;
    {
        Protect guard;
        const I den = a[0] * b[1] - b[0] * a[1];
        approx = AK::Point_2((a[1] * b[2] - b[1] * a[2]) / den, (a[2] * b[0] - b[2] * a[0]) / den);
    }
    return Point2(Point2::Rep(new MeetRep(approx, l.rep, m.rep)));
}

Point3 PlaneProjection::lift(const Point2& q) const {
    const auto& pa = plane.approx();
    const I A = pa.a(), B = pa.b(), C = pa.c(), D = pa.d();
    const auto& qa = q.approx();
    const I u = qa.x(), v = qa.y();
    AK::Point_3 approx;
    {
        // The interval operations of the rational formula, in its order (the coefficients by
        // increasing axis).
        Protect guard;
        switch (dropAxis) {
            case 0:  // (y, z) = (u, v)
                approx = AK::Point_3(-(B * u + C * v + D) / A, u, v);
                break;
            case 1:  // (z, x) = (u, v)
                approx = AK::Point_3(v, -(A * v + C * u + D) / B, u);
                break;
            default:
                approx = AK::Point_3(u, v, -(A * u + B * v + D) / C);
        }
    }
    return Point3(
        Point3::Rep(new LiftRep(approx, q, integers ? integers : planeIntegers(plane), dropAxis)));
}

namespace {

/// The inputs of an EEE curve point, their common integer scale, and its exact evaluation.
struct EeeInputs {
    std::array<Point3, 6> points;  // q1, q2, a1, b1, a2, b2
    FT t;
    std::shared_ptr<const PlaneIntegers> plane;

    /// Homogeneous integer coordinates (X0, X1, X2, W) of R(t), W != 0, and Dp = P . d (zero:
    /// no point).
    void evaluate(std::array<mpz_class, 3>& X, mpz_class& W, mpz_class& Dp) const {
        std::array<const mpq_class*, 18> v;
        for (size_t i = 0; i < 6; ++i) {
            const EK::Point_3& e = CGAL::exact(points[i]);
            v[3 * i] = &e.x();
            v[3 * i + 1] = &e.y();
            v[3 * i + 2] = &e.z();
        }
        const mpq_class& et = CGAL::exact(t);
        // The points over one denominator S, t = tn / td: the points are S-multiples, and L's
        // multiple S td is Lh = q1 td + tn (q2 - q1).
        std::array<mpz_class, 18> c;
        mpz_class S;
        integerize<18>(v, c, &S);
        const mpz_class& tn = et.get_num();
        const mpz_class& td = et.get_den();
        auto P = [&](size_t i, size_t k) -> const mpz_class& { return c[3 * i + k]; };
        std::array<mpz_class, 3> Lh;
        for (size_t k = 0; k < 3; ++k) Lh[k] = P(0, k) * td + tn * (P(1, k) - P(0, k));
        // (a - L) S td for the edge ends, their cross products (multiples of n1, n2) and d.
        auto rel = [&](size_t i) {
            std::array<mpz_class, 3> r;
            for (size_t k = 0; k < 3; ++k) r[k] = P(i, k) * td - Lh[k];
            return r;
        };
        auto crossZ = [](const std::array<mpz_class, 3>& x, const std::array<mpz_class, 3>& y) {
            return std::array<mpz_class, 3>{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                                            x[0] * y[1] - x[1] * y[0]};
        };
        const auto n1 = crossZ(rel(2), rel(3));
        const auto n2 = crossZ(rel(4), rel(5));
        const auto d = crossZ(n1, n2);
        const std::array<mpz_class, 4>& Pl = plane->exact();
        Dp = Pl[0] * d[0] + Pl[1] * d[1] + Pl[2] * d[2];
        // h(L) S td = Pl . Lh + Pl3 S td; R = L - h(L) / (Pl . d) d, over S td Dp.
        const mpz_class H = Pl[0] * Lh[0] + Pl[1] * Lh[1] + Pl[2] * Lh[2] + Pl[3] * S * td;
        for (size_t k = 0; k < 3; ++k) X[k] = Lh[k] * Dp - H * d[k];
        W = S * td * Dp;
    }
};

/// An EEE curve point in a chart (eeeChartPoint).
class EeeRep final : public PointRep2 {
    mutable std::unique_ptr<EeeInputs> in_;
    int axis_;

public:
    EeeRep(const AK::Point_2& a, std::unique_ptr<EeeInputs> in, int axis)
        : PointRep2(a), in_(std::move(in)), axis_(axis) {}
    void update_exact() const override {
        std::array<mpz_class, 3> X;
        mpz_class W, Dp;
        in_->evaluate(X, W, Dp);
        const auto [U, V] = chartAxes(axis_);
        mpz_class W2 = W;
        auto* pet = new typename PointRep2::Indirect(
            EK::Point_2(ratio(X[size_t(U)], W), ratio(X[size_t(V)], W2)));
        this->set_at(pet);
        this->set_ptr(pet);
        in_.reset();
    }
};

}  // namespace

std::optional<Point2> eeeChartPoint(const Point3& q1, const Point3& q2, const Point3& a1,
                                    const Point3& b1, const Point3& a2, const Point3& b2,
                                    const PlaneProjection& proj, const FT& t) {
    // The intervals of eeePoint's rational formula, operation by operation.
    AK::Point_3 r;
    bool zero = false;
    {
        Protect guard;
        const AK::Point_3 &Q1 = q1.approx(), &Q2 = q2.approx(), &A1 = a1.approx(),
                          &B1 = b1.approx(), &A2 = a2.approx(), &B2 = b2.approx();
        const I ti = t.approx();
        const AK::Point_3 L = Q1 + ti * (Q2 - Q1);
        const AK::Vector_3 n1 = CGAL::cross_product(A1 - L, B1 - L);
        const AK::Vector_3 n2 = CGAL::cross_product(A2 - L, B2 - L);
        const AK::Vector_3 d = CGAL::cross_product(n1, n2);
        const AK::Plane_3& pl = proj.plane.approx();
        const I hd = pl.orthogonal_vector() * d;
        zero = CGAL::possibly(hd == 0);
        const I h = pl.a() * L.x() + pl.b() * L.y() + pl.c() * L.z() + pl.d();
        r = L + (-h / hd) * d;
    }
    auto in = std::make_unique<EeeInputs>(EeeInputs{
        {q1, q2, a1, b1, a2, b2}, t, proj.integers ? proj.integers : planeIntegers(proj.plane)});
    if (zero) {  // the intervals cannot tell: the sign of P . d in integers
        std::array<mpz_class, 3> X;
        mpz_class W, Dp;
        in->evaluate(X, W, Dp);
        if (sgn(Dp) == 0) return std::nullopt;
    }
    const auto [U, V] = chartAxes(proj.dropAxis);
    const I c[3] = {r.x(), r.y(), r.z()};
    const AK::Point_2 approx(c[U], c[V]);
    return Point2(Point2::Rep(new EeeRep(approx, std::move(in), proj.dropAxis)));
}

Vector3 cross(const Vector3& u, const Vector3& v) {
    AK::Vector_3 approx;
    {
        Protect guard;
        approx = AK::Construct_cross_product_vector_3()(u.approx(), v.approx());
    }
    return Vector3(Vector3::Rep(new CrossRep(approx, u, v)));
}

std::array<FT, 3> coefficients(const ChartLine& l) {
    const std::array<mpz_class, 3>& c = l.rep->exact();
    return {FT(ET(c[0])), FT(ET(c[1])), FT(ET(c[2]))};
}

std::array<CGAL::Interval_nt<false>, 3> coefficientIntervals(const ChartLine& l) {
    return l.rep->approx;
}

CGAL::Orientation exactOrientation3(const Point3& p, const Point3& q, const Point3& r,
                                    const Point3& t) {
    // Homogeneous integer rows (X, Y, Z, W), W > 0, and the 4x4 determinant by the 2x2 minors
    // of the first two rows and the last two: det [p 1; q 1; r 1; t 1] is
    // -det [q - p, r - p, t - p], CGAL's orientation, and the rows' positive W do not change
    // its sign.
    std::array<std::array<mpz_class, 4>, 4> R;
    const Point3* pts[4] = {&p, &q, &r, &t};
    for (size_t i = 0; i < 4; ++i) {
        const EK::Point_3& e = CGAL::exact(*pts[i]);
        std::array<mpz_class, 3> xyz;
        integerize<3>({&e.x(), &e.y(), &e.z()}, xyz, &R[i][3]);
        for (size_t k = 0; k < 3; ++k) R[i][k] = std::move(xyz[k]);
    }
    auto minor = [&](size_t a, size_t b, size_t i, size_t j) {
        return mpz_class(R[a][i] * R[b][j] - R[a][j] * R[b][i]);
    };
    const mpz_class det =
        minor(0, 1, 0, 1) * minor(2, 3, 2, 3) - minor(0, 1, 0, 2) * minor(2, 3, 1, 3) +
        minor(0, 1, 0, 3) * minor(2, 3, 1, 2) + minor(0, 1, 1, 2) * minor(2, 3, 0, 3) -
        minor(0, 1, 1, 3) * minor(2, 3, 0, 2) + minor(0, 1, 2, 3) * minor(2, 3, 0, 1);
    return CGAL::Orientation(-sgn(det));
}

namespace {

/// The sign of the determinant of three lines' integer coefficients: zero when the lines meet
/// in one point (or two of them are one line).
int det3(const std::array<mpz_class, 3>& a, const std::array<mpz_class, 3>& b,
         const std::array<mpz_class, 3>& c) {
    const mpz_class d = a[0] * (b[1] * c[2] - c[1] * b[2]) - a[1] * (b[0] * c[2] - c[0] * b[2]) +
                        a[2] * (b[0] * c[1] - c[0] * b[1]);
    return sgn(d);
}

}  // namespace

int onLine(const ChartLine& l, const Point2& x) {
    const CGAL::Rep* r = HandleRep::of(x);
    if (r == nullptr || typeid(*r) != typeid(MeetRep)) return -1;
    const auto* m = static_cast<const MeetRep*>(r);
    const std::array<mpz_class, 3>& S = l.rep->exact();
    if (degenerate(S)) return -1;
    return det3(S, m->l().exact(), m->m().exact()) == 0 ? 0 : 1;
}

bool sameMeet(const ChartLine& l, const ChartLine& a, const ChartLine& b) {
    if (a.rep == b.rep) return true;
    return det3(l.rep->exact(), a.rep->exact(), b.rep->exact()) == 0;
}

bool isLine(const ChartLine& l) { return !degenerate(l.rep->exact()); }

}  // namespace dmesh::exact
