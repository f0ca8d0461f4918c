from setuptools import find_packages, setup

package_name = 'emobot_driver'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={package_name: ['calibration.yaml']},
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description='Hardware driver for the EMOBOT six-wheel robot over a serial line; '
                'replaces the simulator.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'driver_node = emobot_driver.node:main',
        ],
    },
)
