// line_element.cpp: the element frame, the end transformation and pin-flag releases.
#include "line_element.hpp"

#include <cmath>
#include <stdexcept>

namespace aeroarma {

Eigen::Matrix3d element_axes(const Eigen::Vector3d& end_a, const Eigen::Vector3d& end_b, const Eigen::Vector3d& v) {
    const Eigen::Vector3d axis = end_b - end_a;
    const double length = axis.norm();
    if (!(length > 0.0)) throw std::invalid_argument("zero length (its ends coincide)");
    const Eigen::Vector3d x = axis / length;
    const Eigen::Vector3d y_raw = v - v.dot(x) * x;
    // v within 1e-8 rad of the axis leaves y to round-off: refused, as NASTRAN refuses it
    if (!(y_raw.norm() > 1e-8 * v.norm())) throw std::invalid_argument("orientation vector parallel to the element's axis");
    const Eigen::Vector3d y = y_raw.normalized();
    Eigen::Matrix3d axes;
    axes.row(0) = x;
    axes.row(1) = y;
    axes.row(2) = x.cross(y);
    return axes;
}

Matrix12 end_transform(const Eigen::Matrix3d& axes, const Eigen::Vector3d& offset_a, const Eigen::Vector3d& offset_b) {
    Matrix12 T = Matrix12::Zero();
    const Eigen::Vector3d offsets[2] = {offset_a, offset_b};
    for (int end = 0; end < 2; end++) {
        const Eigen::Vector3d& w = offsets[end];
        Eigen::Matrix3d w_cross;  // r x w = -[w]x r
        w_cross << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
        const int o = 6 * end;
        T.block<3, 3>(o, o) = axes;
        T.block<3, 3>(o, o + 3) = -axes * w_cross;
        T.block<3, 3>(o + 3, o + 3) = axes;
    }
    return T;
}

void release_dofs(Matrix12& K, unsigned pins) {
    for (int d = 0; d < 12; d++) {
        if (!(pins & (1u << d))) continue;
        const double pivot = K(d, d);
        // one DOF at a time: the same as condensing them together when every pivot is non-zero; a
        // zero pivot (a DOF the element already leaves free) has nothing to release
        if (pivot > 0.0) {
            const Eigen::Matrix<double, 12, 1> column = K.col(d);
            K -= column * column.transpose() / pivot;
        }
        K.row(d).setZero();
        K.col(d).setZero();
    }
}

}  // namespace aeroarma
